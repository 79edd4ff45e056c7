//! Adapters: listing them, picking one, and opening a device, after
//! checking the limits a scene needs (refused clearly when the adapter
//! cannot give them). One device per adapter is opened in a process and
//! shared by every render on it, with the pipelines compiled for it
//! (`Gpu::compiled`) and, where the driver has one, a pipeline cache kept
//! on disk between processes.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use super::error::GpuError;
use crate::Error;

/// What `vitrum info` shows of an adapter.
#[derive(Clone, Debug)]
pub struct AdapterSummary {
    pub index: usize,
    pub name: String,
    pub backend: String,
    pub driver: String,
    pub device_type: String,
    pub max_storage_buffer_binding_size: u64,
    pub max_buffer_size: u64,
    pub max_compute_workgroups_per_dimension: u32,
    pub max_compute_invocations_per_workgroup: u32,
    pub max_storage_buffers_per_shader_stage: u32,
    /// Whether it offers ray queries (`--accel rayquery`), and its largest
    /// acceleration structure's primitives where it does.
    pub ray_query: bool,
    pub max_blas_primitive_count: u32,
}

/// How to fix a machine with no adapter, said once for every such error.
pub const NO_ADAPTER_HELP: &str = "no GPU adapter found: install a Vulkan driver \
(for a software GPU, Mesa's lavapipe: `apt-get install mesa-vulkan-drivers`) or use --backend cpu";

fn instance() -> wgpu::Instance {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
    // Vulkan (Metal, DX12) unless WGPU_BACKEND says otherwise: GL adds a
    // second, slower view of the same devices.
    if std::env::var_os("WGPU_BACKEND").is_none() {
        desc.backends = wgpu::Backends::PRIMARY;
    }
    wgpu::Instance::new(desc)
}

fn instance_backends() -> wgpu::Backends {
    wgpu::Backends::from_env().unwrap_or(wgpu::Backends::PRIMARY)
}

/// All adapters, best first: discrete, integrated, virtual, other, CPU.
pub fn adapters() -> Vec<wgpu::Adapter> {
    let instance = instance();
    let mut list = pollster::block_on(instance.enumerate_adapters(instance_backends()));
    let rank = |a: &wgpu::Adapter| match a.get_info().device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 3,
        wgpu::DeviceType::Cpu => 4,
    };
    list.sort_by_key(rank);
    list
}

pub fn summaries() -> Vec<AdapterSummary> {
    adapters()
        .iter()
        .enumerate()
        .map(|(index, a)| {
            let info = a.get_info();
            let l = a.limits();
            AdapterSummary {
                index,
                name: info.name,
                backend: format!("{:?}", info.backend),
                driver: format!("{} {}", info.driver, info.driver_info)
                    .trim()
                    .to_string(),
                device_type: format!("{:?}", info.device_type),
                max_storage_buffer_binding_size: l.max_storage_buffer_binding_size,
                max_buffer_size: l.max_buffer_size,
                max_compute_workgroups_per_dimension: l.max_compute_workgroups_per_dimension,
                max_compute_invocations_per_workgroup: l.max_compute_invocations_per_workgroup,
                max_storage_buffers_per_shader_stage: l.max_storage_buffers_per_shader_stage,
                ray_query: super::ray_query::offered(a),
                max_blas_primitive_count: l.max_blas_primitive_count,
            }
        })
        .collect()
}

/// The adapter named by `choice` (an index from `vitrum info`, or part of a
/// name, case-insensitive), or the best one.
pub fn select_adapter(choice: Option<&str>) -> Result<wgpu::Adapter, Error> {
    let list = adapters();
    if list.is_empty() {
        return Err(GpuError::NoAdapter.into());
    }
    let Some(choice) = choice else {
        return Ok(list.into_iter().next().expect("list is not empty"));
    };
    let names: Vec<String> = list.iter().map(|a| a.get_info().name).collect();
    let found = match choice.parse::<usize>() {
        Ok(i) => list.into_iter().nth(i),
        Err(_) => {
            let want = choice.to_lowercase();
            list.into_iter()
                .find(|a| a.get_info().name.to_lowercase().contains(&want))
        }
    };
    found.ok_or_else(|| {
        GpuError::UnknownAdapter {
            choice: choice.into(),
            adapters: names
                .iter()
                .enumerate()
                .map(|(i, n)| format!("{i}: {n}"))
                .collect::<Vec<_>>()
                .join(", "),
        }
        .into()
    })
}

/// Resource sizes a render needs from the device.
#[derive(Clone, Copy, Debug)]
pub struct Needs {
    pub largest_buffer: u64,
    /// Which buffer is the largest, for the refusal.
    pub largest_name: &'static str,
    pub workgroups: u32,
    pub workgroup_size: u32,
    pub storage_buffers: u32,
    /// Triangles in the ray-query path's largest bottom-level structure (0
    /// without it).
    pub blas_primitives: u64,
    /// Instances in its top-level structure (0 without it).
    pub tlas_instances: u64,
}

/// An open device, with errors collected instead of panicking.
pub struct Gpu {
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    errors: Arc<Mutex<Vec<GpuError>>>,
    /// Which adapter (see [`adapter_key`]).
    key: String,
    /// Pipelines compiled on this device, by composed source.
    compiled: Mutex<HashMap<String, Arc<super::setup::Pipelines>>>,
    /// The driver's pipeline cache and the file it is kept in, where the
    /// backend has one (Vulkan).
    pub cache: Option<(wgpu::PipelineCache, PathBuf)>,
}

/// Devices opened by this process, one per adapter.
static OPEN: Mutex<Vec<Arc<Gpu>>> = Mutex::new(Vec::new());

/// A cold compile: pipelines about to be compiled that no cache on this
/// machine is known to hold (see [`set_cold_compile_notice`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ColdCompile {
    /// Whether the compiled pipelines are kept for later runs (a pipeline
    /// cache file exists for the adapter; none where `VITRUM_CACHE_DIR` is
    /// empty or the backend has no cache).
    pub cached_after: bool,
}

/// Called just before a cold compile, so a front end can say why the set-up
/// is slow: on lavapipe a mesh scene's first compile took 13-21 s, later
/// runs 1.4 s (docs/gpu.md).
static COLD_COMPILE_NOTICE: Mutex<Option<fn(ColdCompile)>> = Mutex::new(None);

/// Sets (or, with `None`, clears) what is called before a cold compile.
pub fn set_cold_compile_notice(notice: Option<fn(ColdCompile)>) {
    *COLD_COMPILE_NOTICE.lock().expect("notice lock") = notice;
}

/// What tells two adapters apart across `wgpu::Instance`s.
fn adapter_key(info: &wgpu::AdapterInfo) -> String {
    format!(
        "{:?} {} {} {} {} {}",
        info.backend, info.vendor, info.device, info.name, info.driver, info.driver_info
    )
}

/// Where the pipeline cache of an adapter is kept: `$VITRUM_CACHE_DIR`, else
/// `$XDG_CACHE_HOME/vitrum`, else `~/.cache/vitrum`; none when the backend
/// has no cache or `VITRUM_CACHE_DIR` is empty.
fn cache_file(info: &wgpu::AdapterInfo) -> Option<PathBuf> {
    let name = wgpu::util::pipeline_cache_key(info)?;
    let dir = match std::env::var_os("VITRUM_CACHE_DIR") {
        Some(d) if d.is_empty() => return None,
        Some(d) => PathBuf::from(d),
        None => match std::env::var_os("XDG_CACHE_HOME") {
            Some(d) if !d.is_empty() => PathBuf::from(d).join("vitrum"),
            _ => PathBuf::from(std::env::var_os("HOME")?).join(".cache/vitrum"),
        },
    };
    Some(dir.join(name))
}

impl Gpu {
    /// The device on `adapter`, opened on the first call for that adapter
    /// with all the limits it offers and shared afterwards, once the
    /// adapter is checked to give what `needs` asks.
    pub fn shared(adapter: wgpu::Adapter, needs: &Needs) -> Result<Arc<Self>, Error> {
        check(&adapter, needs)?;
        let key = adapter_key(&adapter.get_info());
        let mut open = OPEN.lock().expect("device list lock");
        // A lost device is not handed out again.
        open.retain(|g| !g.lost());
        if let Some(g) = open.iter().find(|g| g.key == key) {
            return Ok(g.clone());
        }
        let gpu = Arc::new(Self::open(adapter, key)?);
        open.push(gpu.clone());
        Ok(gpu)
    }

    fn lost(&self) -> bool {
        self.errors
            .lock()
            .expect("error list lock")
            .iter()
            .any(|e| matches!(e, GpuError::DeviceLost { .. }))
    }

    /// The pipelines for `source`, compiled by `compile` on the first call.
    pub fn compiled(
        &self,
        source: &str,
        compile: impl FnOnce() -> Result<super::setup::Pipelines, Error>,
    ) -> Result<Arc<super::setup::Pipelines>, Error> {
        if let Some(p) = self.compiled.lock().expect("pipeline lock").get(source) {
            return Ok(p.clone());
        }
        let seen = self.seen_file();
        let id = crate::tiles::render_id(source.as_bytes(), "pipelines", "");
        let known = seen
            .as_ref()
            .and_then(|f| std::fs::read_to_string(f).ok())
            .is_some_and(|t| t.lines().any(|l| l == id));
        if !known && let Some(notice) = *COLD_COMPILE_NOTICE.lock().expect("notice lock") {
            notice(ColdCompile {
                cached_after: seen.is_some(),
            });
        }
        // Compiled outside the lock (other sources compile meanwhile); if
        // another thread compiled the same source first, its pipelines win,
        // so every renderer of a source shares one set.
        let p = Arc::new(compile()?);
        let p = self
            .compiled
            .lock()
            .expect("pipeline lock")
            .entry(source.to_string())
            .or_insert(p)
            .clone();
        self.save_cache();
        if !known && let Some(file) = seen {
            // One line per source compiled into the cache; a list that cannot
            // be written only brings the notice back next time.
            let mut text = std::fs::read_to_string(&file).unwrap_or_default();
            text.push_str(&id);
            text.push('\n');
            let _ = crate::io::write_file(&file, text);
        }
        Ok(p)
    }

    /// The list of the sources whose pipelines the cache file holds, beside
    /// it (`NAME.sources`): what tells a cold compile from a cached one
    /// before it starts.
    fn seen_file(&self) -> Option<PathBuf> {
        let (_, file) = self.cache.as_ref()?;
        let mut name = file.clone().into_os_string();
        name.push(".sources");
        Some(name.into())
    }

    /// Writes the driver's pipeline cache back to its file. A cache that
    /// cannot be written is only a cache: the render goes on.
    fn save_cache(&self) {
        if let Some((cache, file)) = &self.cache
            && let Some(data) = cache.get_data()
            && let Some(dir) = file.parent()
            && std::fs::create_dir_all(dir).is_ok()
        {
            let _ = crate::io::write_file(file, data);
        }
    }

    fn open(adapter: wgpu::Adapter, key: String) -> Result<Self, Error> {
        let name = adapter.get_info().name;
        let features = adapter.features()
            & (wgpu::Features::PIPELINE_CACHE | wgpu::Features::EXPERIMENTAL_RAY_QUERY);
        let ray_query = features.contains(wgpu::Features::EXPERIMENTAL_RAY_QUERY);
        let experimental_features = if ray_query {
            // SAFETY: wgpu marks ray queries experimental (gfx-rs/wgpu#6762:
            // its open bugs are in acceleration-structure builds we do not
            // use: updates, compaction, vertex return). Only the ray-query
            // variant's shader and its one build of a static structure use
            // them; every hit the driver reports is tested again by our own
            // intersection code before it is used.
            unsafe { wgpu::ExperimentalFeatures::enabled() }
        } else {
            wgpu::ExperimentalFeatures::disabled()
        };
        // The adapter's own limits: the acceleration-structure maxima
        // included (wgpu's "minimum supported" values ask for more
        // primitives than lavapipe offers).
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("vitrum"),
            required_limits: adapter.limits(),
            required_features: features,
            experimental_features,
            ..Default::default()
        }))
        .map_err(|e| GpuError::Device {
            adapter: name.clone(),
            message: e.to_string(),
        })?;
        let errors = Arc::new(Mutex::new(Vec::new()));
        let sink = errors.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            sink.lock()
                .expect("error list lock")
                .push(GpuError::Reported(e.to_string()));
        }));
        let lost = errors.clone();
        device.set_device_lost_callback(move |reason, message| {
            if reason != wgpu::DeviceLostReason::Destroyed {
                lost.lock()
                    .expect("error list lock")
                    .push(GpuError::DeviceLost {
                        reason: format!("{reason:?}"),
                        message,
                    });
            }
        });
        let cache = match cache_file(&adapter.get_info()) {
            Some(file) if features.contains(wgpu::Features::PIPELINE_CACHE) => {
                let data = std::fs::read(&file).ok();
                // SAFETY: the data is what `get_data` wrote for an adapter
                // with the same `pipeline_cache_key` (the file is named by
                // it); wgpu and the driver validate its header and fall
                // back to an empty cache when it does not match.
                let cache = unsafe {
                    device.create_pipeline_cache(&wgpu::PipelineCacheDescriptor {
                        label: Some("vitrum pipelines"),
                        data: data.as_deref(),
                        fallback: true,
                    })
                };
                Some((cache, file))
            }
            _ => None,
        };
        Ok(Self {
            adapter,
            device,
            queue,
            errors,
            key,
            compiled: Mutex::new(HashMap::new()),
            cache,
        })
    }
}

/// Checks that `adapter` offers what `needs` asks.
fn check(adapter: &wgpu::Adapter, needs: &Needs) -> Result<(), Error> {
    check_limits(&adapter.limits(), &adapter.get_info().name, needs)
}

/// Checks that limits `have` of the adapter `name` cover `needs`.
pub fn check_limits(have: &wgpu::Limits, name: &str, needs: &Needs) -> Result<(), Error> {
    let name = name.to_string();
    let refuse = |limit: &'static str, needed: u64, offered: u64| {
        let (what, advice) = match limit {
            "max_storage_buffer_binding_size" | "max_buffer_size" => (
                needs.largest_name,
                match needs.largest_name {
                    "the samples of a tile" => "a smaller --tile or fewer samples",
                    "the texture texels" => "smaller textures",
                    "the scene records" => "fewer objects",
                    n if n.starts_with("the photon map") => "fewer caustics.photons or passes",
                    _ => "fewer mesh triangles",
                },
            ),
            "max_storage_buffers_per_shader_stage" => {
                ("the shader's storage buffers", "a scene without meshes")
            }
            "max_blas_primitive_count" => (
                "the meshes' acceleration structure",
                "fewer mesh triangles or --accel bvh",
            ),
            "max_tlas_instance_count" => (
                "the meshes' acceleration structure",
                "fewer mesh objects or --accel bvh",
            ),
            _ => ("the tile's dispatch", "a smaller --tile or fewer samples"),
        };
        GpuError::Limit {
            adapter: name.clone(),
            limit,
            needed,
            offered,
            what,
            advice,
        }
    };
    let mut want = wgpu::Limits::downlevel_defaults();
    want.max_storage_buffers_per_shader_stage = needs.storage_buffers;
    want.max_storage_buffer_binding_size = want
        .max_storage_buffer_binding_size
        .max(needs.largest_buffer);
    want.max_buffer_size = want.max_buffer_size.max(needs.largest_buffer);
    want.max_compute_workgroups_per_dimension = want
        .max_compute_workgroups_per_dimension
        .max(needs.workgroups);
    want.max_compute_workgroup_size_x = want.max_compute_workgroup_size_x.max(needs.workgroup_size);
    want.max_compute_invocations_per_workgroup = want
        .max_compute_invocations_per_workgroup
        .max(needs.workgroup_size);
    let checks = [
        (
            "max_storage_buffers_per_shader_stage",
            u64::from(want.max_storage_buffers_per_shader_stage),
            u64::from(have.max_storage_buffers_per_shader_stage),
        ),
        (
            "max_storage_buffer_binding_size",
            want.max_storage_buffer_binding_size,
            have.max_storage_buffer_binding_size,
        ),
        (
            "max_buffer_size",
            want.max_buffer_size,
            have.max_buffer_size,
        ),
        (
            "max_compute_workgroups_per_dimension",
            u64::from(want.max_compute_workgroups_per_dimension),
            u64::from(have.max_compute_workgroups_per_dimension),
        ),
        (
            "max_compute_workgroup_size_x",
            u64::from(want.max_compute_workgroup_size_x),
            u64::from(have.max_compute_workgroup_size_x),
        ),
        (
            "max_compute_invocations_per_workgroup",
            u64::from(want.max_compute_invocations_per_workgroup),
            u64::from(have.max_compute_invocations_per_workgroup),
        ),
        (
            "max_blas_primitive_count",
            needs.blas_primitives,
            u64::from(have.max_blas_primitive_count),
        ),
        (
            "max_tlas_instance_count",
            needs.tlas_instances,
            u64::from(have.max_tlas_instance_count),
        ),
    ];
    for (limit, need, has) in checks {
        if need > has {
            return Err(refuse(limit, need, has).into());
        }
    }
    Ok(())
}

impl Gpu {
    /// The first error the device reported since the last check, if any.
    pub fn take_error(&self) -> Result<(), Error> {
        let mut errors = self.errors.lock().expect("error list lock");
        match errors.drain(..).next() {
            Some(e) => Err(e.into()),
            None => Ok(()),
        }
    }
}
