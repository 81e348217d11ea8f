//! Newmark (average acceleration, β = 1/4, γ = 1/2) + Newton–Raphson for a batch of
//! cases in lockstep.
//!
//! Condensation on the nonlinear DOFs. With S = K_S + K_C + a₀M + a₁(C + Ω₁G)
//! (constant, factorised once per case), each step solves S X = b + E f(y), where b
//! collects the external forces and the Newmark history, E selects the 20 nonlinear
//! DOFs y = EᵀX (12 of the mesh element, u_x/u_y of the four bearings) and f holds
//! the mesh forces F_M − K_M y_m and the Reynolds forces F_b(X_R + y_b, ẏ_b). With
//! Φ = S⁻¹E and G = EᵀΦ (precomputed), X = S⁻¹b + Φ f and the Newton iteration runs on
//! the 20 unknowns only: r(y) = y − Eᵀ S⁻¹ b − G f(y) = 0, J = I − G ∂f/∂y, with the
//! mesh block −K_M of the slices in compression (semi-smooth Newton: the contact set
//! is updated at every iteration until it stops changing) and the bearing blocks
//! ∂F/∂x + a₁ ∂F/∂v from the backend (the CPU backend: the analytic tangent of the
//! field on its cavitated set, `ReynoldsSolver::tangent`; the kernels: their tangent
//! solve), refreshed at most every JACOBIAN_STEPS steps (modified Newton across steps;
//! sooner after a slow step or a halving). Per step
//! the CPU does one m × 2m matrix–vector product ([S⁻¹M | S⁻¹C′] is formed once per
//! step size in `Stepper`), one m × 20 (Φ f) and no triangular solve.
//!
//! Lockstep (the batch backends; on the CPU backend each case runs alone on its own
//! thread, see [`run_batch`]): at every Newton iteration all unconverged cases'
//! bearings go to the backend in one call and all their mesh contacts in another. A case whose Newton
//! iteration fails (no convergence within `simulation.max_newton_iterations`, a
//! bearing error, a singular or non-finite update) retries the step with two half
//! steps (up to 3 halvings, each half step again a Newmark step of its own size) on
//! its own before it is recorded as failed; failed cases leave the batch. The
//! halvings are counted per case (`halvings` in the results).

mod case;
mod closing;
mod halves;
mod lockstep;
mod newmark;
mod newton;
mod outputs;
mod peer;
mod predictor;
mod recovery;
mod schedule;

pub use case::RunOptions;
pub use lockstep::{hold_case, output_window_bytes, HeldCase};
pub use newmark::gemv_acc;
pub use schedule::{run_batch, run_case};
