//! Rust and WGSL cannot drift: the WGSL structs are generated from Rust's
//! (`layout::wgsl_structs`), and naga must lay each out as `#[repr(C)]` does
//! (every member's offset and size, the struct's size); every binding must
//! match Rust's.

use naga::{AddressSpace, TypeInner};
use vitrum::gpu::lists::SceneLists;
use vitrum::gpu::{self, Variant, layout, shader};

fn module() -> naga::Module {
    shader::validate(&Variant::generic().source()).unwrap_or_else(|e| panic!("{e}"))
}

/// The glass scene's specialised source with its unrolled lists.
fn lists_module() -> naga::Module {
    let scene = vitrum::scene::builtin("glass").unwrap().load().unwrap();
    let lists = SceneLists::new(&gpu::encode(&scene)).expect("glass is small enough to unroll");
    let source = Variant::for_scene(&scene).source_with(Some(&lists));
    shader::validate(&source).unwrap_or_else(|e| panic!("{e}"))
}

/// The scene records a variant with unrolled lists reads as uniforms.
const RECORDS: [&str; 4] = ["objects", "materials", "lights", "textures"];

#[test]
fn struct_members_and_sizes_match_rust() {
    let module = module();
    let layouter = {
        let mut l = naga::proc::Layouter::default();
        l.update(module.to_ctx()).unwrap();
        l
    };
    for rust in layout::struct_layouts() {
        let name = rust.name;
        let (handle, ty) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("WGSL has no struct {name}"));
        let TypeInner::Struct {
            members: wgsl,
            span,
        } = &ty.inner
        else {
            panic!("{name} is not a struct in WGSL");
        };
        assert_eq!(*span as usize, rust.size, "size of {name}");
        assert_eq!(
            layouter[handle].size as usize, rust.size,
            "layouter size of {name}"
        );
        // The sizes too: an offset cannot show a last member that is too
        // short for its Rust type, where the struct's padding hides it.
        let wgsl: Vec<(String, usize, usize)> = wgsl
            .iter()
            .map(|m| {
                let name = m.name.clone().unwrap_or_default();
                (name, m.offset as usize, layouter[m.ty].size as usize)
            })
            .collect();
        let rust: Vec<(String, usize, usize)> = rust
            .members
            .iter()
            .map(|m| (m.name.to_string(), m.offset, m.size))
            .collect();
        assert_eq!(wgsl, rust, "members of {name} (name, offset, size)");
    }
}

#[test]
fn bindings_match_rust() {
    check_bindings(&module(), false);
}

#[test]
fn bindings_with_lists_match_rust() {
    check_bindings(&lists_module(), true);
}

/// Every binding in group 0 at Rust's index; only the scene records of a
/// variant with lists are uniform (the render settings are a storage
/// buffer, see types.wgsl).
fn check_bindings(module: &naga::Module, lists: bool) {
    for slot in layout::Slot::ALL {
        let (name, binding) = (&slot.name(), slot.binding());
        let (_, var) = module
            .global_variables
            .iter()
            .find(|(_, v)| v.name.as_deref() == Some(*name))
            .unwrap_or_else(|| panic!("WGSL has no global {name}"));
        let b = var
            .binding
            .as_ref()
            .unwrap_or_else(|| panic!("{name} has no binding"));
        assert_eq!((b.group, b.binding), (0, binding), "binding of {name}");
        let uniform = matches!(var.space, AddressSpace::Uniform);
        assert_eq!(
            uniform,
            lists && RECORDS.contains(name),
            "address space of {name} (lists: {lists})"
        );
    }
}
