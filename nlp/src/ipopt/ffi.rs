//! Hand-written declarations of IPOPT's C interface (`IpStdCInterface.h`,
//! IPOPT 3.11 as shipped by Debian's `coinor-libipopt-dev`).
//!
//! Types, from `IpTypes.hpp`: `Number = double`, `Index = int`, `Int = int`,
//! `Bool = int`. `ApplicationReturnStatus` is a C enum, returned as `int`.
//! Every array is owned by the caller for `CreateIpoptProblem`'s bounds
//! (copied internally) and by IPOPT for the callback arguments (valid only
//! for the duration of the call).

use std::os::raw::{c_char, c_int, c_void};

/// IPOPT's floating-point type (`double`).
pub type Number = f64;
/// IPOPT's index type (`int`).
pub type Index = c_int;
/// IPOPT's integer option type (`int`).
pub type Int = c_int;
/// C boolean (`int`, 0 = false).
pub type Bool = c_int;
/// Opaque `struct IpoptProblemInfo`.
#[repr(C)]
pub struct IpoptProblemInfo {
    _private: [u8; 0],
}
/// `IpoptProblem`: pointer to the opaque problem.
pub type IpoptProblem = *mut IpoptProblemInfo;
/// `UserDataPtr`.
pub type UserDataPtr = *mut c_void;

/// `Eval_F_CB(n, x, new_x, obj_value, user_data)`.
pub type EvalFCb = extern "C" fn(Index, *mut Number, Bool, *mut Number, UserDataPtr) -> Bool;
/// `Eval_Grad_F_CB(n, x, new_x, grad_f, user_data)`.
pub type EvalGradFCb = extern "C" fn(Index, *mut Number, Bool, *mut Number, UserDataPtr) -> Bool;
/// `Eval_G_CB(n, x, new_x, m, g, user_data)`.
pub type EvalGCb = extern "C" fn(Index, *mut Number, Bool, Index, *mut Number, UserDataPtr) -> Bool;
/// `Eval_Jac_G_CB(n, x, new_x, m, nele_jac, iRow, jCol, values, user_data)`:
/// structure call when `values` is null, value call otherwise.
pub type EvalJacGCb = extern "C" fn(
    Index,
    *mut Number,
    Bool,
    Index,
    Index,
    *mut Index,
    *mut Index,
    *mut Number,
    UserDataPtr,
) -> Bool;
/// `Eval_H_CB(n, x, new_x, obj_factor, m, lambda, new_lambda, nele_hess,
/// iRow, jCol, values, user_data)`: structure call when `values` is null.
pub type EvalHCb = extern "C" fn(
    Index,
    *mut Number,
    Bool,
    Number,
    Index,
    *mut Number,
    Bool,
    Index,
    *mut Index,
    *mut Index,
    *mut Number,
    UserDataPtr,
) -> Bool;
/// `Intermediate_CB(alg_mod, iter_count, obj_value, inf_pr, inf_du, mu,
/// d_norm, regularization_size, alpha_du, alpha_pr, ls_trials, user_data)`.
pub type IntermediateCb = extern "C" fn(
    Index,
    Index,
    Number,
    Number,
    Number,
    Number,
    Number,
    Number,
    Number,
    Number,
    Index,
    UserDataPtr,
) -> Bool;

/// `enum ApplicationReturnStatus` values (`IpReturnCodes_inc.h`).
pub mod status {
    use std::os::raw::c_int;
    pub const SOLVE_SUCCEEDED: c_int = 0;
    pub const SOLVED_TO_ACCEPTABLE_LEVEL: c_int = 1;
    pub const INFEASIBLE_PROBLEM_DETECTED: c_int = 2;
    pub const SEARCH_DIRECTION_BECOMES_TOO_SMALL: c_int = 3;
    pub const DIVERGING_ITERATES: c_int = 4;
    pub const USER_REQUESTED_STOP: c_int = 5;
    pub const FEASIBLE_POINT_FOUND: c_int = 6;
    pub const MAXIMUM_ITERATIONS_EXCEEDED: c_int = -1;
    pub const RESTORATION_FAILED: c_int = -2;
    pub const ERROR_IN_STEP_COMPUTATION: c_int = -3;
    pub const MAXIMUM_CPUTIME_EXCEEDED: c_int = -4;
    pub const NOT_ENOUGH_DEGREES_OF_FREEDOM: c_int = -10;
    pub const INVALID_PROBLEM_DEFINITION: c_int = -11;
    pub const INVALID_OPTION: c_int = -12;
    pub const INVALID_NUMBER_DETECTED: c_int = -13;
    pub const UNRECOVERABLE_EXCEPTION: c_int = -100;
    pub const NONIPOPT_EXCEPTION_THROWN: c_int = -101;
    pub const INSUFFICIENT_MEMORY: c_int = -102;
    pub const INTERNAL_ERROR: c_int = -199;
}

unsafe extern "C" {
    /// Creates a problem; copies the four bound arrays; returns null on bad
    /// input. `index_style` 0 = C (0-based) indices.
    pub fn CreateIpoptProblem(
        n: Index,
        x_l: *mut Number,
        x_u: *mut Number,
        m: Index,
        g_l: *mut Number,
        g_u: *mut Number,
        nele_jac: Index,
        nele_hess: Index,
        index_style: Index,
        eval_f: EvalFCb,
        eval_g: EvalGCb,
        eval_grad_f: EvalGradFCb,
        eval_jac_g: EvalJacGCb,
        eval_h: EvalHCb,
    ) -> IpoptProblem;
    /// Frees a problem made by `CreateIpoptProblem`.
    pub fn FreeIpoptProblem(problem: IpoptProblem);
    /// Sets a string option; returns false if the keyword or value is unknown.
    pub fn AddIpoptStrOption(problem: IpoptProblem, keyword: *mut c_char, val: *mut c_char)
    -> Bool;
    /// Sets a numeric option.
    pub fn AddIpoptNumOption(problem: IpoptProblem, keyword: *mut c_char, val: Number) -> Bool;
    /// Sets an integer option.
    pub fn AddIpoptIntOption(problem: IpoptProblem, keyword: *mut c_char, val: Int) -> Bool;
    /// Installs (or with `None`, removes) the per-iteration callback.
    pub fn SetIntermediateCallback(
        problem: IpoptProblem,
        intermediate_cb: Option<IntermediateCb>,
    ) -> Bool;
    /// Solves from the start `x` (length n, overwritten with the solution);
    /// `g` (m), `obj_val`, `mult_g` (m), `mult_x_l` (n), `mult_x_u` (n) are
    /// outputs and may be null.
    pub fn IpoptSolve(
        problem: IpoptProblem,
        x: *mut Number,
        g: *mut Number,
        obj_val: *mut Number,
        mult_g: *mut Number,
        mult_x_l: *mut Number,
        mult_x_u: *mut Number,
        user_data: UserDataPtr,
    ) -> c_int;
}
