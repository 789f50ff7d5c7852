//! The periodic rubber block `[0, L] x [0, H]` meshed with structured quads graded toward the
//! contact face (bottom, `y = 0`), and its degree-of-freedom map.
//!
//! Horizontal: `nx` equal columns of width `h = L / nx`. Vertical: element heights `h r^k`
//! (`r` = grading) until the block reaches `H`, then all scaled so that their sum is exactly `H`.
//! A wavelength `lambda` decays like `exp(-2 pi y / lambda)`, so the height of the elements at
//! depth `y` (about `(r - 1) y`) only needs to resolve the wavelengths that reach that depth.
//!
//! Boundary conditions eliminated in the dof map:
//! * periodic left/right: node column `nx` is node column `0` (`u(0, y) = u(L, y)`);
//! * top face (`y = H`): `u_x = 0`, `u_y = w`, one shared plate dof loaded by `F_z = p0 L`;
//! * bottom face: free, in contact with the road.
//!
//! Unknowns: `u_x, u_y` of node `(i, j)`, `j < ny`, at `2 (j nx + i)`; the plate dof `w` at
//! `2 nx ny`; the contact multipliers of the bottom nodes after it.

/// The structured mesh.
#[derive(Debug, Clone)]
pub struct BlockMesh {
    /// Columns (= bottom nodes = contact nodes).
    pub nx: usize,
    /// Element rows.
    pub ny: usize,
    /// Window length `L` (m).
    pub length: f64,
    /// Node row heights above the contact face (m), `ys[0] = 0`, `ys[ny] = H`.
    pub ys: Vec<f64>,
}

impl BlockMesh {
    /// A block of length `length`, height `height`, `nx` columns, grading `ratio >= 1`.
    pub fn new(length: f64, height: f64, nx: usize, ratio: f64) -> BlockMesh {
        let h = length / nx as f64;
        let mut sizes = Vec::new();
        let mut total = 0.0;
        let mut size = h;
        while total < height * (1.0 - 1e-9) {
            sizes.push(size);
            total += size;
            size *= ratio;
        }
        // Avoid a sliver on top: merge the last element if it overshoots by more than half.
        if sizes.len() > 1 && total - height > 0.5 * sizes[sizes.len() - 1] {
            let last = sizes.pop().unwrap_or(0.0);
            total -= last;
        }
        let scale = height / total;
        let mut ys = vec![0.0];
        let mut y = 0.0;
        for s in &sizes {
            y += s * scale;
            ys.push(y);
        }
        let ny = sizes.len();
        ys[ny] = height;
        BlockMesh { nx, ny, length, ys }
    }

    /// Horizontal element size `h` (m).
    pub fn h(&self) -> f64 {
        self.length / self.nx as f64
    }

    /// Number of elements.
    pub fn elements(&self) -> usize {
        self.nx * self.ny
    }

    /// Index of the plate dof.
    pub fn plate_dof(&self) -> usize {
        2 * self.nx * self.ny
    }

    /// Index of the first contact multiplier.
    pub fn first_multiplier(&self) -> usize {
        self.plate_dof() + 1
    }

    /// Total unknowns.
    pub fn unknowns(&self) -> usize {
        self.first_multiplier() + self.nx
    }

    /// `[u_x, u_y]` dof of node `(i, j)` (`i` taken modulo `nx`); `None` for a fixed value.
    pub fn node_dofs(&self, i: usize, j: usize) -> [Option<usize>; 2] {
        let i = i % self.nx;
        if j == self.ny {
            [None, Some(self.plate_dof())]
        } else {
            let b = 2 * (j * self.nx + i);
            [Some(b), Some(b + 1)]
        }
    }

    /// The nodes `(i, j)` of element `(ie, je)`, counter-clockwise from bottom left.
    pub fn element_nodes(&self, ie: usize, je: usize) -> [(usize, usize); 4] {
        [(ie, je), (ie + 1, je), (ie + 1, je + 1), (ie, je + 1)]
    }

    /// The 8 dofs of element `(ie, je)`.
    pub fn element_dofs(&self, ie: usize, je: usize) -> [Option<usize>; 8] {
        let mut d = [None; 8];
        for (a, (i, j)) in self.element_nodes(ie, je).iter().enumerate() {
            let nd = self.node_dofs(*i, *j);
            d[2 * a] = nd[0];
            d[2 * a + 1] = nd[1];
        }
        d
    }

    /// Reference corner coordinates of an element in row `je` (all elements of a row are equal
    /// rectangles up to a shift), with the origin at its bottom-left corner.
    pub fn row_corners(&self, je: usize) -> [[f64; 2]; 4] {
        let h = self.h();
        let dy = self.ys[je + 1] - self.ys[je];
        [[0.0, 0.0], [h, 0.0], [h, dy], [0.0, dy]]
    }
}
