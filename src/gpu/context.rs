//! The process's `wgpu` instance, adapter choice and devices, with errors turned into `Result`s.
//!
//! wgpu reports most failures asynchronously: validation and out-of-memory errors go to error
//! scopes (caught here around every group of GPU calls and returned as errors with messages),
//! anything outside a scope to the device's uncaptured-error handler (which wgpu's default makes
//! a panic; ours records the message, and the next call on the device returns it), and device
//! loss to a callback that marks the device lost, so that the next use fails with the reason and
//! the next [`Gpu::open`] creates a fresh device.

use crate::error::{Error, Result};
use parking_lot::Mutex;
use std::any::Any;
use std::collections::HashMap;
use std::sync::{Arc, OnceLock};

/// Which adapters a caller accepts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AdapterChoice {
    /// A discrete GPU, else an integrated one, else a virtual one: never a CPU (software) adapter.
    /// What `--engine auto` uses.
    Hardware,
    /// The best adapter there is, a CPU adapter such as lavapipe included: what `--engine gpu`
    /// uses (so the GPU engine runs on the CPU where nothing else exists, e.g. in CI).
    Any,
}

static INSTANCE: OnceLock<wgpu::Instance> = OnceLock::new();

/// The one `wgpu` instance of the process, created on first use.
pub fn instance() -> &'static wgpu::Instance {
    INSTANCE.get_or_init(|| {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = wgpu::Backends::VULKAN | wgpu::Backends::METAL | wgpu::Backends::DX12;
        wgpu::Instance::new(desc)
    })
}

fn rank(t: wgpu::DeviceType, choice: AdapterChoice) -> Option<u32> {
    use wgpu::DeviceType::*;
    match (t, choice) {
        (DiscreteGpu, _) => Some(0),
        (IntegratedGpu, _) => Some(1),
        (VirtualGpu, _) => Some(2),
        (Cpu, AdapterChoice::Any) => Some(3),
        (Other, AdapterChoice::Any) => Some(4),
        _ => None,
    }
}

/// Every adapter the instance finds.
pub fn adapters() -> Vec<wgpu::Adapter> {
    pollster::block_on(instance().enumerate_adapters(wgpu::Backends::all()))
}

fn describe_adapter(info: &wgpu::AdapterInfo) -> String {
    format!(
        "{} ({:?}, {:?}, driver {} {})",
        info.name,
        info.device_type,
        info.backend,
        if info.driver.is_empty() { "unknown" } else { &info.driver },
        info.driver_info
    )
    .trim_end()
    .to_string()
}

/// The adapter `choice` picks, or an error naming what is missing.
pub fn pick_adapter(choice: AdapterChoice) -> Result<wgpu::Adapter> {
    let all = adapters();
    let best = all
        .iter()
        .filter_map(|a| rank(a.get_info().device_type, choice).map(|r| (r, a)))
        .min_by_key(|(r, _)| *r)
        .map(|(_, a)| a.clone());
    best.ok_or_else(|| {
        let found: Vec<String> = all.iter().map(|a| describe_adapter(&a.get_info())).collect();
        match choice {
            AdapterChoice::Any => Error::gpu(
                "no GPU adapter: wgpu found no Vulkan, Metal or DX12 device (on Linux install a Vulkan driver; \
                 mesa-vulkan-drivers provides lavapipe, which runs the GPU engine on the CPU)",
            ),
            AdapterChoice::Hardware => Error::gpu(format!(
                "no discrete or integrated GPU adapter (found: {})",
                if found.is_empty() { "none".to_string() } else { found.join("; ") }
            )),
        }
    })
}

/// An open device on one adapter.
pub struct Gpu {
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    pub limits: wgpu::Limits,
    lost: Arc<Mutex<Option<String>>>,
    uncaptured: Arc<Mutex<Vec<String>>>,
    /// What each stage compiled once for this device (shader module, layouts, pipelines), by
    /// stage name: compiling takes seconds (tens on lavapipe), so a new scene snapshot or camera
    /// must not repeat it. Type-erased so that this module needs no stage's types.
    compiled: Mutex<HashMap<&'static str, Arc<dyn Any + Send + Sync>>>,
}

/// Devices already open, per choice.
static OPEN: Mutex<[Option<Arc<Gpu>>; 2]> = Mutex::new([None, None]);

impl Gpu {
    /// The process's device for `choice`, opened on first use (and again after a loss).
    pub fn open(choice: AdapterChoice) -> Result<Arc<Gpu>> {
        let slot = choice as usize;
        let mut open = OPEN.lock();
        if let Some(g) = &open[slot]
            && g.lost.lock().is_none()
        {
            return Ok(g.clone());
        }
        let g = Arc::new(Gpu::open_new(choice)?);
        open[slot] = Some(g.clone());
        Ok(g)
    }

    /// A device of its own (not shared with the rest of the process): for tests that break it.
    pub fn open_new(choice: AdapterChoice) -> Result<Gpu> {
        let adapter = pick_adapter(choice)?;
        let info = adapter.get_info();
        // The adapter's own limits, so that large scenes get the buffers the hardware allows.
        let limits = adapter.limits();
        let desc =
            wgpu::DeviceDescriptor { label: Some("solstice"), required_limits: limits.clone(), ..Default::default() };
        let (device, queue) = pollster::block_on(adapter.request_device(&desc))
            .map_err(|e| Error::gpu(format!("{}: cannot open the device: {e}", describe_adapter(&info))))?;
        let lost = Arc::new(Mutex::new(None));
        let uncaptured = Arc::new(Mutex::new(Vec::new()));
        {
            let lost = lost.clone();
            device.set_device_lost_callback(move |reason, message| {
                *lost.lock() = Some(format!("{reason:?}: {message}"));
            });
            let uncaptured = uncaptured.clone();
            device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
                uncaptured.lock().push(e.to_string());
            }));
        }
        Ok(Gpu { adapter, device, queue, info, limits, lost, uncaptured, compiled: Mutex::new(HashMap::new()) })
    }

    /// The adapter in words: name, type, backend, driver.
    pub fn describe(&self) -> String {
        describe_adapter(&self.info)
    }

    /// What `compile` builds for stage `key` on this device, built on the first call and shared
    /// after it (a failed build is not kept: the next call tries again). The lock is held while
    /// compiling, so that two threads never compile the same stage twice.
    pub fn compiled<T: Send + Sync + 'static>(
        &self,
        key: &'static str,
        compile: impl FnOnce(&Gpu) -> Result<T>,
    ) -> Result<Arc<T>> {
        let mut map = self.compiled.lock();
        if let Some(v) = map.get(key) {
            return v
                .clone()
                .downcast::<T>()
                .map_err(|_| Error::gpu(format!("GPU stage {key}: compiled twice as two types")));
        }
        let v = Arc::new(compile(self)?);
        map.insert(key, v.clone());
        Ok(v)
    }

    /// Whether the device was lost (and why).
    pub fn lost_reason(&self) -> Option<String> {
        self.lost.lock().clone()
    }

    /// An error if the device was lost or an error arrived outside any scope.
    pub fn check(&self, what: &str) -> Result<()> {
        if let Some(r) = self.lost_reason() {
            return Err(Error::gpu(format!("{what}: the GPU device was lost ({r}) on {}", self.describe())));
        }
        let errors: Vec<String> = std::mem::take(&mut *self.uncaptured.lock());
        if !errors.is_empty() {
            return Err(Error::gpu(format!("{what}: GPU error on {}: {}", self.describe(), errors.join("; "))));
        }
        Ok(())
    }

    /// Run `f` (GPU calls) inside validation and out-of-memory error scopes; a captured error
    /// becomes `Err` with `what` and the adapter in its message.
    pub fn scoped<T>(&self, what: &str, f: impl FnOnce() -> T) -> Result<T> {
        self.check(what)?;
        let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let memory = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let value = f();
        let oom = pollster::block_on(memory.pop());
        let invalid = pollster::block_on(validation.pop());
        if let Some(e) = oom {
            return Err(Error::gpu(format!("{what}: out of GPU memory on {}: {e}", self.describe())));
        }
        if let Some(e) = invalid {
            return Err(Error::gpu(format!("{what}: GPU validation error on {}: {e}", self.describe())));
        }
        self.check(what)?;
        Ok(value)
    }

    /// Refuse a buffer of `bytes` that the adapter cannot hold or bind (before asking wgpu).
    pub fn check_buffer(&self, what: &str, bytes: u64) -> Result<()> {
        let max_binding = self.limits.max_storage_buffer_binding_size;
        let max = self.limits.max_buffer_size.min(max_binding);
        if bytes > max {
            return Err(Error::gpu(format!(
                "{what} needs a {bytes}-byte buffer, over the adapter's limit of {max} bytes \
                 (max_buffer_size {}, max_storage_buffer_binding_size {max_binding}) on {}: \
                 the scene is too large for this GPU",
                self.limits.max_buffer_size,
                self.describe()
            )));
        }
        Ok(())
    }

    /// An uninitialised buffer of `size` bytes for `usage`, refused past the adapter's limits.
    pub fn buffer(&self, what: &str, size: u64, usage: wgpu::BufferUsages) -> Result<wgpu::Buffer> {
        self.check_buffer(what, size)?;
        self.scoped(what, || {
            self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(what),
                size,
                usage,
                mapped_at_creation: false,
            })
        })
    }

    /// A storage buffer holding `data`, padded with zeros to at least 256 bytes: wgpu binds no
    /// empty buffers, and a binding must hold one record of its array (the largest is 144 bytes).
    pub fn storage(&self, what: &str, data: &[u8]) -> Result<wgpu::Buffer> {
        use wgpu::util::DeviceExt;
        self.check_buffer(what, data.len() as u64)?;
        let mut padded;
        let contents = if data.len() < 256 || !data.len().is_multiple_of(16) {
            padded = data.to_vec();
            padded.resize((data.len().div_ceil(16) * 16).max(256), 0);
            &padded[..]
        } else {
            data
        };
        self.scoped(what, || {
            self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(what),
                contents,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            })
        })
    }
}

/// What the engines can run on, in words: for `solstice gpu-info` and `sol_engine_info`.
pub fn engine_info() -> String {
    let mut s = String::from("engines: cpu, gpu (wgpu 31, WGSL compute)\n");
    let all = adapters();
    if all.is_empty() {
        s.push_str("no GPU adapter: wgpu found no Vulkan, Metal or DX12 device\n");
        s.push_str("auto: cpu\n");
        return s;
    }
    for a in &all {
        let info = a.get_info();
        let l = a.limits();
        s.push_str(&format!("adapter: {}\n", describe_adapter(&info)));
        s.push_str(&format!(
            "  limits: max_buffer_size {}, max_storage_buffer_binding_size {}, \
             max_compute_workgroups_per_dimension {}, max_compute_invocations_per_workgroup {}, \
             max_storage_buffers_per_shader_stage {}\n",
            l.max_buffer_size,
            l.max_storage_buffer_binding_size,
            l.max_compute_workgroups_per_dimension,
            l.max_compute_invocations_per_workgroup,
            l.max_storage_buffers_per_shader_stage
        ));
    }
    let pick = |c| pick_adapter(c).map(|a| describe_adapter(&a.get_info()));
    match pick(AdapterChoice::Any) {
        Ok(d) => s.push_str(&format!("gpu: {d}\n")),
        Err(e) => s.push_str(&format!("gpu: {e}\n")),
    }
    match pick(AdapterChoice::Hardware) {
        Ok(d) => s.push_str(&format!("auto: gpu, {d}\n")),
        Err(_) => s.push_str("auto: cpu (no discrete or integrated GPU)\n"),
    }
    s
}
