//! Buffer layouts shared by Rust and WGSL (issue 6).
//!
//! Contract pinned here: every struct a kernel reads or writes has, in the WGSL
//! that the executor compiles (common.wgsl prepended) as parsed by naga (wgpu's
//! own front end), the same size and the same member names and offsets as the
//! `#[repr(C)]` Rust struct of `gearsweep::kernels`, and its storage-array stride
//! equals the Rust size; the bindings of each kernel have the types the executor's
//! bind-group layout declares.

use gearsweep::kernels::mesh_contact::{MeshCase, MeshOut, MeshSlice, SliceOut};
use gearsweep::kernels::reynolds::{ReynoldsOut, ReynoldsQuery, ReynoldsSlot};
use gearsweep::kernels::{DispatchParams, MESH_CONTACT_WGSL, REYNOLDS_WGSL};
use std::mem::{offset_of, size_of};

/// (struct name, Rust size, [(member, Rust offset)]).
type Layout = (&'static str, usize, Vec<(&'static str, usize)>);

macro_rules! layout {
    ($t:ty, $name:literal, [$($f:ident),* $(,)?]) => {
        ($name, size_of::<$t>(), vec![$((stringify!($f), offset_of!($t, $f))),*])
    };
}

fn parse(src: &str) -> naga::Module {
    let m = naga::front::wgsl::parse_str(src).unwrap_or_else(|e| panic!("{}", e.emit_to_string(src)));
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::empty())
        .validate(&m)
        .unwrap_or_else(|e| panic!("{}", e.emit_to_string(src)));
    m
}

fn check(module: &naga::Module, kernel: &str, layouts: &[Layout], bad: &mut Vec<String>) {
    for (name, size, members) in layouts {
        let Some((_, ty)) = module.types.iter().find(|(_, t)| t.name.as_deref() == Some(*name)) else {
            bad.push(format!("{kernel}: struct {name} not declared in the WGSL"));
            continue;
        };
        let naga::TypeInner::Struct { members: wm, span } = &ty.inner else {
            bad.push(format!("{kernel}: {name} is not a struct"));
            continue;
        };
        if *span as usize != *size {
            bad.push(format!("{kernel}: {name}: WGSL size {span} vs Rust {size}"));
        }
        if wm.len() != members.len() {
            bad.push(format!(
                "{kernel}: {name}: WGSL has {} members, Rust {}",
                wm.len(),
                members.len()
            ));
        }
        for (w, (rn, ro)) in wm.iter().zip(members) {
            if w.name.as_deref() != Some(*rn) || w.offset as usize != *ro {
                bad.push(format!(
                    "{kernel}: {name}: WGSL member {:?} at {} vs Rust {rn} at {ro}",
                    w.name, w.offset
                ));
            }
        }
        eprintln!("{kernel}: {name}: {} bytes, {} members: ok", span, wm.len());
    }
    // Storage arrays: stride = Rust size of the element.
    for (_, gv) in module.global_variables.iter() {
        let ty = &module.types[gv.ty];
        if let naga::TypeInner::Array { base, stride, .. } = ty.inner {
            let en = module.types[base].name.clone().unwrap_or_else(|| "scalar".into());
            if let Some((_, size, _)) = layouts.iter().find(|(n, _, _)| *n == en) {
                if stride as usize != *size {
                    bad.push(format!("{kernel}: array<{en}> stride {stride} vs Rust size {size}"));
                }
            }
        }
    }
}

/// The (group, binding) → (address space, read-only) of a kernel's globals.
fn bindings(module: &naga::Module) -> Vec<(u32, String)> {
    let mut v: Vec<(u32, String)> = module
        .global_variables
        .iter()
        .filter_map(|(_, g)| {
            g.binding.as_ref().map(|b| {
                assert_eq!(b.group, 0);
                (b.binding, format!("{:?}", g.space))
            })
        })
        .collect();
    v.sort();
    v
}

#[test]
fn reynolds_layouts_match() {
    let m = parse(REYNOLDS_WGSL);
    let mut bad = Vec::new();
    check(
        &m,
        "reynolds",
        &[
            layout!(DispatchParams, "DispatchParams", [base, count, nodes, reserved]),
            layout!(ReynoldsSlot, "ReynoldsSlot", [groove_angle, beta, groove, reserved]),
            layout!(ReynoldsQuery, "ReynoldsQuery", [x, y, vx, vy, omega, ps, slot, flags]),
            layout!(
                ReynoldsOut,
                "ReynoldsOut",
                [force, dforce, pmax, imax, side, grad, inlet, iterations, status, flips]
            ),
        ],
        &mut bad,
    );
    let b = bindings(&m);
    let want = [
        "Uniform",
        "Storage { access: StorageAccess(LOAD) }",
        "Storage { access: StorageAccess(LOAD) }",
    ];
    for (k, w) in want.iter().enumerate() {
        if b[k].1 != *w {
            bad.push(format!("reynolds binding {k}: {} vs {w}", b[k].1));
        }
    }
    assert_eq!(b.len(), 5, "reynolds: 5 bindings");
    assert!(bad.is_empty(), "{} layout mismatches:\n{}", bad.len(), bad.join("\n"));
}

#[test]
fn mesh_contact_layouts_match() {
    let m = parse(MESH_CONTACT_WGSL);
    let mut bad = Vec::new();
    check(
        &m,
        "mesh_contact",
        &[
            layout!(DispatchParams, "DispatchParams", [base, count, nodes, reserved]),
            layout!(MeshSlice, "MeshSlice", [v, stiffness]),
            layout!(MeshCase, "MeshCase", [first, count, gap_first, flags, x]),
            layout!(MeshOut, "MeshOut", [k, fnet, n_active, active_set]),
            layout!(SliceOut, "SliceOut", [delta, load]),
        ],
        &mut bad,
    );
    assert_eq!(bindings(&m).len(), 6, "mesh_contact: 6 bindings");
    assert!(bad.is_empty(), "{} layout mismatches:\n{}", bad.len(), bad.join("\n"));
}

#[test]
fn film2d_layouts_match() {
    use gearsweep::kernels::film2d::{FilmOut, FilmQuery, FilmSlot};
    let m = parse(gearsweep::kernels::FILM2D_WGSL);
    let mut bad = Vec::new();
    check(
        &m,
        "film2d",
        &[
            layout!(DispatchParams, "DispatchParams", [base, count, nodes, reserved]),
            layout!(
                FilmSlot,
                "FilmSlot",
                [groove_angle, dz, nodes, axial, groove, max_sweeps, tol, sor]
            ),
            layout!(FilmQuery, "FilmQuery", [ex, ey, vx, vy, omega, supply, slot, flags]),
            layout!(
                FilmOut,
                "FilmOut",
                [fx, fy, p_max, k_max, cavitated, sweeps, status, change]
            ),
        ],
        &mut bad,
    );
    let b = bindings(&m);
    let kinds: Vec<&str> = b.iter().map(|(_, k)| k.as_str()).collect();
    assert_eq!(
        kinds,
        [
            "Uniform",
            "Storage { access: StorageAccess(LOAD) }",
            "Storage { access: StorageAccess(LOAD) }",
            "Storage { access: StorageAccess(LOAD | STORE) }",
            "Storage { access: StorageAccess(LOAD | STORE) }",
        ],
        "film2d bindings: {b:?}"
    );
    assert!(bad.is_empty(), "{bad:#?}");
}
