//! The whole skeleton as one statically indeterminate 3D frame, by the direct stiffness method
//! (12-dof beam elements, Przemieniecki, *Theory of Matrix Structural Analysis*, ch. 5 and 6:
//! element stiffness from the flexibility of the element clamped at one end).

use nalgebra::{Matrix3, Matrix6, Point3, SMatrix, Vector3};

use crate::bar::{skew, Bar};
use crate::error::FrameError;
use crate::skeleton::Skeleton;

/// The rigid-motion map `O(r) = [[I, -[r]_x], [0, I]]`: node displacement and rotation
/// `(u, theta)` give the motion `(u + theta x r, theta)` of the point at offset `r` (m).
pub fn rigid(r: &Vector3<f64>) -> Matrix6<f64> {
    let mut o = Matrix6::identity();
    o.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-skew(r)));
    o
}

/// The three 6x6 blocks `(K_cc, K_cp, K_pp)` (N/m, N, N m per block's rows and columns) of the
/// 12x12 stiffness of `bar` between the child node at `xc` and the parent node at `xp` (m),
/// with `flexibility` its flexibility about its end (from [`Bar::flexibility`]).
///
/// `K_22 = F^-1` is the stiffness of the end against its start clamped; the element's
/// deformation is `delta = B_p d_p + B_c d_c` with `B_p = O(p' - x_p)`, `B_c = -O(p' - x_c)`
/// (`p'` the bar's end; the offsets from the nodes to the bar's ends are rigid links), and
/// `K = B^T K_22 B` (Przemieniecki eq. 6.23 in this flexibility form).
pub fn element_blocks(bar: &Bar, flexibility: &Matrix6<f64>, xc: &Point3<f64>, xp: &Point3<f64>) -> Option<(Matrix6<f64>, Matrix6<f64>, Matrix6<f64>)> {
    let k22 = flexibility.cholesky()?.inverse();
    let end = bar.end();
    let bc = -rigid(&(end - xc));
    let bp = rigid(&(end - xp));
    Some((bc.transpose() * k22 * bc, bc.transpose() * k22 * bp, bp.transpose() * k22 * bp))
}

/// The full 12x12 element stiffness (child dofs first, then parent), see [`element_blocks`].
pub fn element_stiffness(bar: &Bar, flexibility: &Matrix6<f64>, xc: &Point3<f64>, xp: &Point3<f64>) -> Option<SMatrix<f64, 12, 12>> {
    let (kcc, kcp, kpp) = element_blocks(bar, flexibility, xc, xp)?;
    let mut k = SMatrix::<f64, 12, 12>::zeros();
    k.fixed_view_mut::<6, 6>(0, 0).copy_from(&kcc);
    k.fixed_view_mut::<6, 6>(0, 6).copy_from(&kcp);
    k.fixed_view_mut::<6, 6>(6, 0).copy_from(&kcp.transpose());
    k.fixed_view_mut::<6, 6>(6, 6).copy_from(&kpp);
    Some(k)
}

/// The displacement per unit force at node 0 (`A`) of every node of `skeleton` solved as one
/// frame with the nodes `clamped[i]` fully fixed (m/N, 3x3 per node: column `j` is the
/// displacement under a unit force along axis `j`).
///
/// The skeleton is a tree, so the global system `K d = f` is solved by eliminating nodes from
/// the leaves to the root (static condensation, no fill-in): for child `c` of `p`,
/// `S_p += K_pp - K_pc (K_cc + S_c)^-1 K_cp`, then `S_A d_A = [f; 0]` and back substitution
/// `d_c = -(K_cc + S_c)^-1 K_cp d_p`. Cost linear in the node count.
pub fn whole_frame_compliance(skeleton: &Skeleton, clamped: &[bool]) -> Result<Vec<Matrix3<f64>>, FrameError> {
    let n = skeleton.positions.len();
    if !clamped.iter().any(|&c| c) {
        return Err(FrameError::NoSupport);
    }
    let mut depth = vec![0usize; n];
    for v in 1..n {
        let mut d = 0;
        let mut u = v;
        while skeleton.parent[u] != usize::MAX {
            u = skeleton.parent[u];
            d += 1;
        }
        depth[v] = d;
    }
    let mut order: Vec<usize> = (1..n).collect();
    order.sort_by(|&a, &b| depth[b].cmp(&depth[a]).then(a.cmp(&b)));
    let mut schur = vec![Matrix6::zeros(); n];
    let mut back = vec![Matrix6::zeros(); n];
    for &c in &order {
        let p = skeleton.parent[c];
        let bar = skeleton.bars[c].as_ref().expect("every non-root node has a bar");
        let (kcc, kcp, kpp) = match skeleton.blocks[c] {
            Some(b) => b,
            None => element_blocks(bar, &skeleton.flexibility[c], &skeleton.positions[c], &skeleton.positions[p])
                .ok_or(FrameError::Singular { node: c })?,
        };
        if clamped[c] {
            schur[p] += kpp;
            continue;
        }
        let chol = (kcc + schur[c]).cholesky().ok_or(FrameError::Singular { node: c })?;
        let x = chol.solve(&kcp);
        schur[p] += kpp - kcp.transpose() * x;
        back[c] = x;
    }
    let mut disp = vec![SMatrix::<f64, 6, 3>::zeros(); n];
    if !clamped[0] {
        let chol = schur[0].cholesky().ok_or(FrameError::Singular { node: 0 })?;
        let mut rhs = SMatrix::<f64, 6, 3>::zeros();
        rhs.fixed_view_mut::<3, 3>(0, 0).copy_from(&Matrix3::identity());
        disp[0] = chol.solve(&rhs);
    }
    for &c in order.iter().rev() {
        if !clamped[c] {
            disp[c] = -back[c] * disp[skeleton.parent[c]];
        }
    }
    Ok(disp.iter().map(|d| d.fixed_view::<3, 3>(0, 0).into_owned()).collect())
}
