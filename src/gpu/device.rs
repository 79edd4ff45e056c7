//! Adapters: listing them, picking one, and opening a device with the limits
//! a scene needs, refused clearly when the adapter cannot give them.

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
    pub workgroups: u32,
    pub workgroup_size: u32,
    pub storage_buffers: u32,
}

/// An open device, with errors collected instead of panicking.
pub struct Gpu {
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    errors: Arc<Mutex<Vec<GpuError>>>,
}

impl Gpu {
    /// Opens a device on `adapter` with what `needs` asks, after checking
    /// the adapter can give it.
    pub fn open(adapter: wgpu::Adapter, needs: &Needs) -> Result<Self, Error> {
        let have = adapter.limits();
        let name = adapter.get_info().name;
        let refuse = |limit: &'static str, needed: u64, offered: u64| GpuError::Limit {
            adapter: name.clone(),
            limit,
            needed,
            offered,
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
        want.max_compute_workgroup_size_x =
            want.max_compute_workgroup_size_x.max(needs.workgroup_size);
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
        ];
        for (limit, need, has) in checks {
            if need > has {
                return Err(refuse(limit, need, has).into());
            }
        }
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("vitrum"),
            required_limits: want,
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
        Ok(Self {
            adapter,
            device,
            queue,
            errors,
        })
    }

    /// The first error the device reported since the last check, if any.
    pub fn take_error(&self) -> Result<(), Error> {
        let mut errors = self.errors.lock().expect("error list lock");
        match errors.drain(..).next() {
            Some(e) => Err(e.into()),
            None => Ok(()),
        }
    }
}
