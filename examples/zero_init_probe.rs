//! What WGSL's zero-initialised function-scope arrays cost on the adapter:
//! a dispatch of one invocation per pixel of an 800x800 image that only
//! declares the trace kernel's big arrays (the ray stack of 9 entries of
//! 64 bytes, and per walk a BVH stack of 32 u32 and a crossing list of
//! 8 + 8 f32) and reads one element at a lane-varying index, against the
//! same dispatch without them. `WALKS` walks per invocation (default 16:
//! a depth-8 glass path's nearest and shadow walks).
//! `cargo run --release --example zero_init_probe`.

use std::time::Instant;

const WITH: &str = r#"
struct Entry { a: vec4<f32>, b: vec4<f32>, c: vec4<f32>, d: vec4<f32> }
struct Crossings { t: array<f32, 8>, left: array<f32, 8>, count: u32 }
@group(0) @binding(0) var<storage, read_write> out: array<f32>;

fn walk(i: u32) -> f32 {
    var stack: array<u32, 32>;
    var c: Crossings;
    return f32(stack[i % 32u]) + c.t[i % 8u];
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    var rays: array<Entry, 9>;
    var s = rays[id.x % 9u].a.x;
    for (var k = 0u; k < WALKSu; k++) {
        s += walk(id.x + k);
    }
    out[id.x] = s;
}
"#;

const WITHOUT: &str = r#"
@group(0) @binding(0) var<storage, read_write> out: array<f32>;

fn walk(i: u32) -> f32 {
    return f32(i % 32u) * 0.0;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    var s = 0.0;
    for (var k = 0u; k < WALKSu; k++) {
        s += walk(id.x + k);
    }
    out[id.x] = s;
}
"#;

fn main() {
    let walks: u32 = std::env::var("WALKS")
        .ok()
        .and_then(|w| w.parse().ok())
        .unwrap_or(16);
    let n: u32 = 800 * 800;
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter =
        pollster::block_on(instance.request_adapter(&Default::default())).expect("an adapter");
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("zero-init probe"),
        required_limits: adapter.limits(),
        ..Default::default()
    }))
    .expect("a device");
    let out = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("out"),
        size: u64::from(n) * 4,
        usage: wgpu::BufferUsages::STORAGE,
        mapped_at_creation: false,
    });
    println!(
        "adapter: {}; {n} invocations, {walks} walks each",
        adapter.get_info().name
    );
    for (name, text) in [
        ("without arrays", WITHOUT),
        ("with arrays", WITH),
        ("without arrays", WITHOUT),
        ("with arrays", WITH),
    ] {
        let source = text.replace("WALKS", &walks.to_string());
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(name),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(name),
            layout: None,
            module: &module,
            entry_point: Some("main"),
            compilation_options: Default::default(),
            cache: None,
        });
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(name),
            layout: &pipeline.get_bind_group_layout(0),
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: out.as_entire_binding(),
            }],
        });
        let run = || {
            let mut enc = device.create_command_encoder(&Default::default());
            {
                let mut pass = enc.begin_compute_pass(&Default::default());
                pass.set_pipeline(&pipeline);
                pass.set_bind_group(0, &bind, &[]);
                pass.dispatch_workgroups(n.div_ceil(64), 1, 1);
            }
            queue.submit([enc.finish()]);
            device
                .poll(wgpu::PollType::wait_indefinitely())
                .expect("the dispatch finishes");
        };
        // The first dispatch compiles the pipeline on lavapipe.
        run();
        let start = Instant::now();
        let reps = 5;
        for _ in 0..reps {
            run();
        }
        let s = start.elapsed().as_secs_f64() / f64::from(reps);
        println!("{name}: {s:.4} s per 800x800 dispatch");
    }
}
