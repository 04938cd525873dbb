//! Opening a GPU: enumerate the adapters wgpu offers, keep those that can
//! run compute shaders, prefer real GPUs to software ones, and let the user
//! choose by name or kind (the `--adapter` flag or GROUNDSEG_ADAPTER).

use crate::error::{Error, Result};

/// Environment variable naming the adapter to use (same syntax as `--adapter`).
pub const ADAPTER_ENV: &str = "GROUNDSEG_ADAPTER";

/// An opened device and the adapter it came from.
pub struct GpuContext {
    /// The adapter.
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// The adapter's description.
    pub info: wgpu::AdapterInfo,
}

/// Gives the Vulkan loader's window-system code a runtime directory when
/// the environment has none (`XDG_RUNTIME_DIR` unset, or not a folder):
/// a private folder under the temporary directory. Without it, Mesa's
/// drivers print `error: XDG_RUNTIME_DIR is invalid or not set in the
/// environment.` each time an adapter is enumerated, although compute needs
/// no window. Call it at the start of a program, before any thread starts
/// (it sets an environment variable). Returns the folder it set, if any.
pub fn quiet_loader_environment() -> Option<std::path::PathBuf> {
    const VAR: &str = "XDG_RUNTIME_DIR";
    if std::env::var_os(VAR).is_some_and(|d| std::path::Path::new(&d).is_dir()) {
        return None;
    }
    let user = std::env::var("USER").unwrap_or_else(|_| "user".into());
    let dir = std::env::temp_dir().join(format!("groundseg-xdg-{user}"));
    std::fs::create_dir_all(&dir).ok()?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700)).ok()?;
    }
    std::env::set_var(VAR, &dir);
    Some(dir)
}

fn rank(t: wgpu::DeviceType) -> u8 {
    match t {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 3,
        wgpu::DeviceType::Cpu => 4,
    }
}

/// One line describing an adapter: name, kind, backend, driver.
pub fn describe(info: &wgpu::AdapterInfo) -> String {
    let driver = [info.driver.as_str(), info.driver_info.as_str()]
        .iter()
        .filter(|s| !s.is_empty())
        .cloned()
        .collect::<Vec<_>>()
        .join(" ");
    format!(
        "{} ({:?}, {:?}, {})",
        info.name,
        info.device_type,
        info.backend,
        if driver.is_empty() {
            "driver unknown"
        } else {
            &driver
        }
    )
}

fn matches(info: &wgpu::AdapterInfo, choice: &str) -> bool {
    let c = choice.to_ascii_lowercase();
    match c.as_str() {
        "software" | "cpu" => info.device_type == wgpu::DeviceType::Cpu,
        "hardware" | "gpu" => info.device_type != wgpu::DeviceType::Cpu,
        "discrete" => info.device_type == wgpu::DeviceType::DiscreteGpu,
        "integrated" => info.device_type == wgpu::DeviceType::IntegratedGpu,
        _ => {
            info.name.to_ascii_lowercase().contains(&c)
                || format!("{:?}", info.backend).to_ascii_lowercase() == c
        }
    }
}

fn compute_adapters() -> Vec<wgpu::Adapter> {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let mut adapters: Vec<wgpu::Adapter> =
        pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()))
            .into_iter()
            .filter(|a| {
                a.get_downlevel_capabilities()
                    .flags
                    .contains(wgpu::DownlevelFlags::COMPUTE_SHADERS)
            })
            .collect();
    adapters.sort_by_key(|a| rank(a.get_info().device_type));
    adapters
}

/// Every compute-capable adapter's description and device type, best
/// first: what `engine::choose` decides `auto` from.
pub fn adapter_kinds() -> Vec<(String, wgpu::DeviceType)> {
    compute_adapters()
        .iter()
        .map(|a| {
            let info = a.get_info();
            (describe(&info), info.device_type)
        })
        .collect()
}

/// Descriptions of every compute-capable adapter, best first.
pub fn list_adapters() -> Vec<String> {
    compute_adapters()
        .iter()
        .map(|a| describe(&a.get_info()))
        .collect()
}

impl GpuContext {
    /// Opens the best adapter, or the one `choice` names (a substring of its
    /// name, a backend such as `vulkan`, or one of `software`, `hardware`,
    /// `discrete`, `integrated`). With no choice, GROUNDSEG_ADAPTER is read.
    pub fn open(choice: Option<&str>) -> Result<GpuContext> {
        let env_choice = std::env::var(ADAPTER_ENV).ok().filter(|s| !s.is_empty());
        let choice = choice.map(str::to_string).or(env_choice);
        let adapters = compute_adapters();
        if adapters.is_empty() {
            return Err(Error::NoAdapter(
                "wgpu found no adapter with compute shaders (install a Vulkan driver, e.g. Debian's mesa-vulkan-drivers for lavapipe)".into(),
            ));
        }
        let adapter = match &choice {
            None => adapters.into_iter().next().expect("not empty"),
            Some(c) => {
                let names: Vec<String> = adapters.iter().map(|a| describe(&a.get_info())).collect();
                adapters
                    .into_iter()
                    .find(|a| matches(&a.get_info(), c))
                    .ok_or_else(|| {
                        Error::NoAdapter(format!(
                            "no adapter matches `{c}`; available: {}",
                            names.join("; ")
                        ))
                    })?
            }
        };
        GpuContext::on(adapter)
    }

    /// Opens the `index`th compute adapter of `list_adapters` (0 is the best).
    pub fn open_nth(index: usize) -> Result<GpuContext> {
        let adapter = compute_adapters()
            .into_iter()
            .nth(index)
            .ok_or_else(|| Error::NoAdapter(format!("no compute adapter number {index}")))?;
        GpuContext::on(adapter)
    }

    /// A device and queue on an adapter.
    fn on(adapter: wgpu::Adapter) -> Result<GpuContext> {
        let info = adapter.get_info();
        let limits = adapter.limits();
        let required_limits = wgpu::Limits {
            max_storage_buffer_binding_size: limits.max_storage_buffer_binding_size,
            max_buffer_size: limits.max_buffer_size,
            max_storage_buffers_per_shader_stage: limits
                .max_storage_buffers_per_shader_stage
                .min(8),
            ..wgpu::Limits::downlevel_defaults()
        };
        let desc = wgpu::DeviceDescriptor {
            label: Some("groundseg"),
            required_features: wgpu::Features::empty(),
            required_limits,
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        };
        let (device, queue) = pollster::block_on(adapter.request_device(&desc))
            .map_err(|e| Error::NoAdapter(format!("{}: {e}", describe(&info))))?;
        Ok(GpuContext {
            adapter,
            device,
            queue,
            info,
        })
    }

    /// One line naming the adapter and its driver.
    pub fn describe(&self) -> String {
        describe(&self.info)
    }
}
