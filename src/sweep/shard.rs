//! `--shard K/N`: shard K (1-based) of N takes the velocity indices `i` with `i % N == K - 1`,
//! so shards of a Slurm job array (`--shard $((SLURM_ARRAY_TASK_ID))/$SLURM_ARRAY_TASK_COUNT`)
//! share the work evenly whatever the order of the velocities.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// 1-based.
    pub index: usize,
    pub count: usize,
}

impl Shard {
    pub fn parse(s: &str) -> Result<Shard, String> {
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| format!("\"{s}\" is not of the form K/N, e.g. 2/8"))?;
        let k: usize = k
            .trim()
            .parse()
            .map_err(|_| format!("\"{k}\" is not a whole number"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| format!("\"{n}\" is not a whole number"))?;
        if n == 0 || k == 0 || k > n {
            return Err(format!("{k}/{n}: need 1 <= K <= N"));
        }
        Ok(Shard { index: k, count: n })
    }

    /// Whether velocity index `i` (0-based) belongs to this shard.
    pub fn contains(&self, i: usize) -> bool {
        i % self.count == self.index - 1
    }
}
