//! The WGSL plant against `src/engine/layout.rs`, without a GPU: `shaders/plant.wgsl` is parsed with
//! naga and every struct it binds (and every struct inside those) must have its `layout.rs`
//! twin with the same size, field names, offsets and types; every constant it declares must
//! have the same value as in `layout::SHADER_CONSTANTS`, and every entry there must be in it.

use std::collections::BTreeMap;

use naga::{ArraySize, Expression, Handle, Literal, Module, Scalar, ScalarKind, Type, TypeInner};
use sifrc::engine::layout::*;

const SHADER: &str = include_str!("../shaders/plant.wgsl");

fn module() -> Module {
    naga::front::wgsl::parse_str(SHADER).unwrap_or_else(|e| panic!("{}", e.emit_to_string(SHADER)))
}

/// A naga type as Rust would name it: `u32`, `[u32; 12]`, or a struct's name.
fn rust_name(module: &Module, ty: Handle<Type>) -> String {
    let t = &module.types[ty];
    match &t.inner {
        TypeInner::Scalar(Scalar { kind: ScalarKind::Uint, width: 4 }) => "u32".into(),
        TypeInner::Array { base, size: ArraySize::Constant(n), .. } => {
            format!("[{}; {n}]", rust_name(module, *base))
        }
        TypeInner::Struct { .. } => t.name.clone().expect("structs are named"),
        other => format!("{other:?}"),
    }
}

/// The shader's layout of struct `ty`: its size and its fields, in the mirror's terms.
fn shader_struct(module: &Module, ty: Handle<Type>) -> (usize, Vec<Field>) {
    let TypeInner::Struct { members, span } = &module.types[ty].inner else { unreachable!() };
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).expect("layouts");
    let fields = members
        .iter()
        .map(|m| Field {
            name: Box::leak(m.name.clone().expect("named members").into_boxed_str()),
            offset: m.offset as usize,
            size: layouter[m.ty].size as usize,
            ty: Box::leak(rust_name(module, m.ty).into_boxed_str()),
        })
        .collect();
    (*span as usize, fields)
}

/// Every struct the shader binds, and every struct inside those, by name.
fn bound_structs(module: &Module) -> BTreeMap<String, Handle<Type>> {
    fn visit(module: &Module, ty: Handle<Type>, out: &mut BTreeMap<String, Handle<Type>>) {
        match &module.types[ty].inner {
            TypeInner::Struct { members, .. } => {
                out.insert(module.types[ty].name.clone().expect("named"), ty);
                for m in members {
                    visit(module, m.ty, out);
                }
            }
            TypeInner::Array { base, .. } => visit(module, *base, out),
            _ => {}
        }
    }
    let mut out = BTreeMap::new();
    for (_, var) in module.global_variables.iter().filter(|(_, v)| v.binding.is_some()) {
        visit(module, var.ty, &mut out);
    }
    out
}

#[test]
fn every_bound_struct_has_its_twin_with_the_same_layout() {
    let module = module();
    let bound = bound_structs(&module);
    assert!(bound.len() >= 5, "found the bound structs: {:?}", bound.keys());
    for (name, &ty) in &bound {
        let twin = MIRRORED.iter().find(|m| m.name == name.as_str());
        let twin =
            twin.unwrap_or_else(|| panic!("plant.wgsl binds struct {name}, which has no twin in layout.rs"));
        let (size, fields) = shader_struct(&module, ty);
        let rust: Vec<Field> = (twin.fields)()
            .into_iter()
            .map(|f| Field { ty: f.ty.rsplit("::").next().expect("a name"), ..f })
            .collect();
        assert_eq!(fields, rust, "fields of {name}: plant.wgsl (left) and layout.rs (right)");
        assert_eq!(size, twin.size, "size of {name}: plant.wgsl (left) and layout.rs (right)");
    }
    for m in &MIRRORED {
        assert!(bound.contains_key(m.name), "layout.rs mirrors {}, which plant.wgsl does not bind", m.name);
    }
}

#[test]
fn every_shader_constant_has_the_value_of_its_twin() {
    let module = module();
    let mut shader = BTreeMap::new();
    for (_, c) in module.constants.iter() {
        let name = c.name.clone().expect("named constants");
        let value = match module.global_expressions[c.init] {
            Expression::Literal(Literal::U32(v)) => v,
            ref other => panic!("constant {name} is not a u32 literal: {other:?}"),
        };
        shader.insert(name, value);
    }
    for (name, value) in &shader {
        let twin = SHADER_CONSTANTS.iter().find(|(n, _)| n == name);
        let (_, rust) =
            twin.unwrap_or_else(|| panic!("plant.wgsl declares {name}, which has no twin in layout.rs"));
        assert_eq!(value, rust, "{name}: plant.wgsl (left) and layout.rs (right)");
    }
    for (name, _) in SHADER_CONSTANTS {
        assert!(shader.contains_key(*name), "layout.rs lists {name}, which plant.wgsl does not declare");
    }
}

#[test]
fn vehicle_packing_round_trips() {
    for &(t, i, l, m) in
        &[(0, 0, LANE_L, THROUGH), (57_599, 3, LANE_R, LEFT), ((1 << 26) - 1, 2, LANE_M, RIGHT)]
    {
        let v = pack_vehicle(t, i, l, m);
        assert_eq!(
            (vehicle_time(v), vehicle_approach(v), vehicle_lane(v), vehicle_movement(v)),
            (t, i, l, m)
        );
        assert_eq!(vehicle_time(retimed(v, 7)), 7);
        assert_eq!(retimed(retimed(v, 7), t), v);
    }
}
