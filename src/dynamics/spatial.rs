//! Planar (sagittal) spatial algebra in world coordinates.
//!
//! The sagittal plane is x (forward) / z (up); rotations are about +y, so a positive angle turns +z towards +x.
//! Every spatial quantity here is expressed in the **world frame with the world origin as reference point**
//! (Featherstone's planar vectors, ordered `(angular, x, z)`):
//!
//! * motion `v = (ω, v_Ox, v_Oz)`: ω about +y and the velocity of the body-fixed point passing through the origin;
//! * force `f = (n_O, f_x, f_z)`: the moment about +y through the origin and the force.
//!
//! Working in world coordinates removes every coordinate transform from the recursions (CRBA, RNEA, ABA): a
//! composite inertia is a plain sum and a joint axis is a 3-vector written once per forward-kinematics call.

/// ω × r for ω about +y and r = (x, z): `(ω r_z, −ω r_x)`.
#[inline]
pub fn cross_wr(w: f64, r: [f64; 2]) -> [f64; 2] {
    [w * r[1], -w * r[0]]
}

/// y-component of r × f for r, f in the x–z plane: `r_z f_x − r_x f_z`.
#[inline]
pub fn cross_rf(r: [f64; 2], f: [f64; 2]) -> f64 {
    r[1] * f[0] - r[0] * f[1]
}

/// Rotation by `angle` about +y applied to a local vector `(x, z)`: `(c x + s z, −s x + c z)`.
#[inline]
pub fn rotate(cs: (f64, f64), p: [f64; 2]) -> [f64; 2] {
    let (c, s) = cs;
    [c * p[0] + s * p[1], -s * p[0] + c * p[1]]
}

/// Planar spatial motion vector `(ω, v_Ox, v_Oz)`, world frame, reference point at the origin.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion {
    /// Angular velocity about +y, rad/s.
    pub w: f64,
    /// Linear velocity x of the body point at the origin, m/s.
    pub x: f64,
    /// Linear velocity z of the body point at the origin, m/s.
    pub z: f64,
}

/// Planar spatial force vector `(n_O, f_x, f_z)`, world frame, moment about +y through the origin.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Force {
    /// Moment about +y through the world origin, N·m.
    pub n: f64,
    /// Force x, N.
    pub x: f64,
    /// Force z, N.
    pub z: f64,
}

impl Motion {
    /// The zero motion.
    pub const ZERO: Motion = Motion { w: 0.0, x: 0.0, z: 0.0 };

    /// `(ω, v_Ox, v_Oz)`.
    #[inline]
    pub fn new(w: f64, x: f64, z: f64) -> Self {
        Motion { w, x, z }
    }
    /// `k·self`.
    #[inline]
    pub fn scale(self, k: f64) -> Motion {
        Motion::new(self.w * k, self.x * k, self.z * k)
    }
    /// Axpy: `self + k·o`.
    #[inline]
    pub fn add_scaled(self, o: Motion, k: f64) -> Motion {
        Motion::new(self.w + k * o.w, self.x + k * o.x, self.z + k * o.z)
    }
    /// Motion cross product `self ×ₘ m = (0, ω m_z − v_z m_ω, −ω m_x + v_x m_ω)`.
    #[inline]
    pub fn cross_motion(self, m: Motion) -> Motion {
        Motion::new(0.0, self.w * m.z - self.z * m.w, -self.w * m.x + self.x * m.w)
    }
    /// Force cross product `self ×* f = (v_z f_x − v_x f_z, ω f_z, −ω f_x)` (dual of `cross_motion`).
    #[inline]
    pub fn cross_force(self, f: Force) -> Force {
        Force::new(self.z * f.x - self.x * f.z, self.w * f.z, -self.w * f.x)
    }
    /// Pairing with a force: power `m · f`.
    #[inline]
    pub fn dot(self, f: Force) -> f64 {
        self.w * f.n + self.x * f.x + self.z * f.z
    }
    /// Linear velocity of the body-fixed point at world position `p`: `v_O + ω × p`.
    #[inline]
    pub fn point_velocity(self, p: [f64; 2]) -> [f64; 2] {
        let c = cross_wr(self.w, p);
        [self.x + c[0], self.z + c[1]]
    }
}

impl Force {
    /// The zero force.
    pub const ZERO: Force = Force { n: 0.0, x: 0.0, z: 0.0 };

    /// `(n_O, f_x, f_z)`.
    #[inline]
    pub fn new(n: f64, x: f64, z: f64) -> Self {
        Force { n, x, z }
    }
    /// The spatial force of a point force `f` (world, N) applied at world point `p` (m).
    #[inline]
    pub fn at_point(p: [f64; 2], f: [f64; 2]) -> Self {
        Force::new(cross_rf(p, f), f[0], f[1])
    }
    /// Axpy: `self + k·o`.
    #[inline]
    pub fn add_scaled(self, o: Force, k: f64) -> Force {
        Force::new(self.n + k * o.n, self.x + k * o.x, self.z + k * o.z)
    }
}

/// Rigid-body spatial inertia in world coordinates: mass `m`, first moment `h = m·c` (c the world CoM) and the
/// rotational inertia about the origin `i_o = I_c + m |c|²`. As a matrix acting on `(ω, v_x, v_z)`:
///
/// ```text
/// [ i_o   h_z  −h_x ]
/// [ h_z   m     0   ]
/// [ −h_x  0     m   ]
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Inertia {
    /// Mass, kg.
    pub m: f64,
    /// First moment x, m·c_x, kg·m.
    pub hx: f64,
    /// First moment z, m·c_z, kg·m.
    pub hz: f64,
    /// Rotational inertia about +y through the world origin, kg·m².
    pub io: f64,
}

impl Inertia {
    /// The zero inertia (a massless body).
    pub const ZERO: Inertia = Inertia {
        m: 0.0,
        hx: 0.0,
        hz: 0.0,
        io: 0.0,
    };

    /// Body of mass `m` with centre of mass at world point `c` and rotational inertia `ic` about it.
    #[inline]
    pub fn from_body(m: f64, c: [f64; 2], ic: f64) -> Self {
        Inertia {
            m,
            hx: m * c[0],
            hz: m * c[1],
            io: ic + m * (c[0] * c[0] + c[1] * c[1]),
        }
    }
    /// Momentum `I v`.
    #[inline]
    pub fn momentum(self, v: Motion) -> Force {
        Force::new(
            self.io * v.w + self.hz * v.x - self.hx * v.z,
            self.hz * v.w + self.m * v.x,
            -self.hx * v.w + self.m * v.z,
        )
    }
    /// Kinetic energy `½ vᵀ I v`.
    #[inline]
    pub fn kinetic_energy(self, v: Motion) -> f64 {
        0.5 * v.dot(self.momentum(v))
    }
    /// The inertia as the symmetric 3×3 matrix of the type docs.
    #[inline]
    pub fn to_sym(self) -> Sym3 {
        Sym3 {
            a: [self.io, self.hz, -self.hx, self.m, 0.0, self.m],
        }
    }
}

/// Symmetric 3×3 matrix (articulated-body inertia), upper triangle `[a00, a01, a02, a11, a12, a22]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sym3 {
    /// Upper triangle, row by row: `[a00, a01, a02, a11, a12, a22]`.
    pub a: [f64; 6],
}

impl Sym3 {
    /// The matrix times a motion, `A·v` (a force).
    #[inline]
    pub fn momentum(&self, v: Motion) -> Force {
        let a = &self.a;
        Force::new(
            a[0] * v.w + a[1] * v.x + a[2] * v.z,
            a[1] * v.w + a[3] * v.x + a[4] * v.z,
            a[2] * v.w + a[4] * v.x + a[5] * v.z,
        )
    }
    /// `self += o`.
    #[inline]
    pub fn add_assign(&mut self, o: &Sym3) {
        for k in 0..6 {
            self.a[k] += o.a[k];
        }
    }
    /// `self − u uᵀ / d`.
    #[inline]
    pub fn sub_outer(&self, u: Force, dinv: f64) -> Sym3 {
        let a = &self.a;
        Sym3 {
            a: [
                a[0] - u.n * u.n * dinv,
                a[1] - u.n * u.x * dinv,
                a[2] - u.n * u.z * dinv,
                a[3] - u.x * u.x * dinv,
                a[4] - u.x * u.z * dinv,
                a[5] - u.z * u.z * dinv,
            ],
        }
    }
}

impl std::ops::Add for Motion {
    type Output = Motion;
    #[inline]
    fn add(self, o: Motion) -> Motion {
        Motion::new(self.w + o.w, self.x + o.x, self.z + o.z)
    }
}

impl std::ops::Add for Force {
    type Output = Force;
    #[inline]
    fn add(self, o: Force) -> Force {
        Force::new(self.n + o.n, self.x + o.x, self.z + o.z)
    }
}

impl std::ops::Sub for Force {
    type Output = Force;
    #[inline]
    fn sub(self, o: Force) -> Force {
        Force::new(self.n - o.n, self.x - o.x, self.z - o.z)
    }
}

impl std::ops::Add for Inertia {
    type Output = Inertia;
    #[inline]
    fn add(self, o: Inertia) -> Inertia {
        Inertia {
            m: self.m + o.m,
            hx: self.hx + o.hx,
            hz: self.hz + o.hz,
            io: self.io + o.io,
        }
    }
}
