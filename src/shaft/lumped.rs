//! Lumped parts of the shaft lines: rigid disks, point springs (to ground or
//! between two DOFs), thrust bearings, elastic couplings with the inertia of the
//! machine behind them. Each part adds itself to global matrices given the
//! global DOF indices it acts on.

use nalgebra::DMatrix;

/// A rigid disk at a node (kg, kg·m²): adds m on u_x, u_y, u_z, I_d on θ_x, θ_y,
/// I_p on θ_z, and I_p per unit spin to the gyroscopic matrix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidDisk {
    /// Mass (kg).
    pub mass: f64,
    /// Polar moment of inertia about the spin axis (kg·m²).
    pub polar_inertia: f64,
    /// Diametral moment of inertia about a diameter through the centre (kg·m²).
    pub diametral_inertia: f64,
}

impl RigidDisk {
    /// Annular disk of outer/inner diameters D, d and width b (m) of density ρ (kg/m³):
    /// m = ρπ(D²−d²)b/4, I_p = m(R²+r²)/2, I_d = m(3(R²+r²) + b²)/12.
    pub fn annulus(outer_diameter: f64, inner_diameter: f64, width: f64, density: f64) -> Self {
        let r2 = 0.25 * (outer_diameter.powi(2) + inner_diameter.powi(2));
        let mass = density * std::f64::consts::FRAC_PI_4 * (outer_diameter.powi(2) - inner_diameter.powi(2)) * width;
        RigidDisk {
            mass,
            polar_inertia: 0.5 * mass * r2,
            diametral_inertia: mass * (3.0 * r2 + width * width) / 12.0,
        }
    }

    /// Adds the disk to M at the node whose first global DOF is `node` (6 DOFs).
    pub fn add_mass(&self, m: &mut DMatrix<f64>, node: usize) {
        for i in 0..3 {
            m[(node + i, node + i)] += self.mass;
        }
        m[(node + 3, node + 3)] += self.diametral_inertia;
        m[(node + 4, node + 4)] += self.diametral_inertia;
        m[(node + 5, node + 5)] += self.polar_inertia;
    }

    /// Adds `spin_ratio`·I_p to the gyroscopic matrix G (per unit pinion speed):
    /// +I_p on (θ_x, θ_y), −I_p on (θ_y, θ_x), as for the shaft element.
    pub fn add_gyroscopic(&self, g: &mut DMatrix<f64>, node: usize, spin_ratio: f64) {
        g[(node + 3, node + 4)] += spin_ratio * self.polar_inertia;
        g[(node + 4, node + 3)] -= spin_ratio * self.polar_inertia;
    }
}

/// A linear spring on one DOF, to ground or to another DOF (N/m or N·m/rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointSpring {
    /// Global DOF index of the first end.
    pub dof: usize,
    /// Global DOF index of the second end; `None` for ground.
    pub other: Option<usize>,
    /// Stiffness (N/m for translations, N·m/rad for rotations).
    pub stiffness: f64,
}

impl PointSpring {
    /// Adds the spring to K.
    pub fn add_to(&self, k: &mut DMatrix<f64>) {
        k[(self.dof, self.dof)] += self.stiffness;
        if let Some(o) = self.other {
            k[(o, o)] += self.stiffness;
            k[(self.dof, o)] -= self.stiffness;
            k[(o, self.dof)] -= self.stiffness;
        }
    }
}

/// Thrust bearing: an axial spring from a node's u_z to ground (N/m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThrustBearing {
    /// First global DOF of the node (u_z is `node + 2`).
    pub node: usize,
    /// Axial stiffness (N/m).
    pub stiffness: f64,
}

impl ThrustBearing {
    /// Adds the bearing to K.
    pub fn add_to(&self, k: &mut DMatrix<f64>) {
        PointSpring {
            dof: self.node + 2,
            other: None,
            stiffness: self.stiffness,
        }
        .add_to(k);
    }
}

/// Elastic coupling between a shaft end node and a machine (motor or brake):
/// torsional spring between the node's θ_z and the machine's rotation DOF, lateral
/// springs from the node's u_x, u_y to ground (the machine's frame is fixed), and
/// the machine's polar inertia on its DOF.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElasticCoupling {
    /// First global DOF of the shaft end node.
    pub node: usize,
    /// Global DOF of the machine rotation (a lumped DOF).
    pub machine_dof: usize,
    /// Torsional stiffness (N·m/rad).
    pub torsional_stiffness: f64,
    /// Lateral stiffness per direction (N/m), 0 for none.
    pub lateral_stiffness: f64,
    /// Polar inertia of the machine (kg·m²).
    pub machine_inertia: f64,
}

impl ElasticCoupling {
    /// Adds the coupling's springs to K.
    pub fn add_stiffness(&self, k: &mut DMatrix<f64>) {
        PointSpring {
            dof: self.node + 5,
            other: Some(self.machine_dof),
            stiffness: self.torsional_stiffness,
        }
        .add_to(k);
        for d in 0..2 {
            PointSpring {
                dof: self.node + d,
                other: None,
                stiffness: self.lateral_stiffness,
            }
            .add_to(k);
        }
    }

    /// Adds the machine inertia to M.
    pub fn add_mass(&self, m: &mut DMatrix<f64>) {
        m[(self.machine_dof, self.machine_dof)] += self.machine_inertia;
    }
}

/// A linear support from a node to ground (a rolling bearing, a squeeze-film damper as
/// a linear element, an extra support): lateral 2×2 stiffness and damping on
/// (u_x, u_y), rows the force components (F = −K u − C u̇), an axial spring on u_z
/// and a tilting spring on each of θ_x, θ_y.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearGroundSupport {
    /// First global DOF of the node.
    pub node: usize,
    /// Lateral stiffness [[k_xx, k_xy], [k_yx, k_yy]] (N/m).
    pub stiffness: [[f64; 2]; 2],
    /// Lateral damping [[c_xx, c_xy], [c_yx, c_yy]] (N·s/m).
    pub damping: [[f64; 2]; 2],
    /// Axial stiffness (N/m).
    pub axial_stiffness: f64,
    /// Tilting stiffness about x and about y each (N·m/rad).
    pub tilting_stiffness: f64,
}

impl LinearGroundSupport {
    /// Adds the support's stiffness to K.
    pub fn add_stiffness(&self, k: &mut DMatrix<f64>) {
        for i in 0..2 {
            for j in 0..2 {
                k[(self.node + i, self.node + j)] += self.stiffness[i][j];
            }
        }
        k[(self.node + 2, self.node + 2)] += self.axial_stiffness;
        k[(self.node + 3, self.node + 3)] += self.tilting_stiffness;
        k[(self.node + 4, self.node + 4)] += self.tilting_stiffness;
    }

    /// Adds the support's lateral damping to C.
    pub fn add_damping(&self, c: &mut DMatrix<f64>) {
        for i in 0..2 {
            for j in 0..2 {
                c[(self.node + i, self.node + j)] += self.damping[i][j];
            }
        }
    }
}
