//! The wgpu backend: `shaders/plant.wgsl`, one invocation per job, over the very buffers of
//! the CPU backend (`layout.rs`). Jobs are grouped by arrival table, 32 to a workgroup, so a
//! workgroup streams its table's admission events through workgroup memory once for all of
//! them. Batches larger than the device's limits are split into parts; each part is re-packed
//! with only the tables it uses, and the next part is prepared and submitted while the GPU
//! still runs the previous one.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex};

use crate::engine::{Backend, Batch};
use crate::error::{Error, Result};
use crate::layout::*;

/// Jobs per workgroup: `WORKGROUP` in plant.wgsl.
pub const WORKGROUP: usize = 32;
/// Parts in flight at once (one being read back while the next runs).
const IN_FLIGHT: usize = 2;
/// No part buffer is made larger than this, whatever the device allows.
const MAX_PART_BYTES: u64 = 256 << 20;

pub const SHADER: &str = include_str!("../shaders/plant.wgsl");

/// Which adapters `GpuBackend::new` accepts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Adapters {
    /// A real GPU only (integrated, discrete or virtual), not a CPU emulation.
    Hardware,
    /// Anything, including software Vulkan (lavapipe), which is slower than rayon.
    Any,
}

pub struct GpuBackend {
    device: wgpu::Device,
    queue: wgpu::Queue,
    pipeline: wgpu::ComputePipeline,
    info: wgpu::AdapterInfo,
    max_binding: u64,
    max_groups_per_dim: u32,
    /// The first uncaptured error or device loss, reported by the next `run`.
    failure: Arc<Mutex<Option<String>>>,
}

impl GpuBackend {
    /// Open the best adapter allowed by `adapters`, or say why none could be had.
    pub fn new(adapters: Adapters) -> std::result::Result<GpuBackend, String> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let found = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::PRIMARY));
        let software = |a: &wgpu::Adapter| a.get_info().device_type == wgpu::DeviceType::Cpu;
        let adapter = found
            .iter()
            .filter(|a| adapters == Adapters::Any || !software(a))
            .min_by_key(|a| software(a)) // prefer hardware when both exist
            .ok_or_else(|| match (found.is_empty(), adapters) {
                (true, _) => "no GPU adapter found (no Vulkan/Metal/DX12/GL driver)".to_string(),
                (false, Adapters::Hardware) => format!(
                    "only software adapters found ({}); use --backend gpu to run on them anyway",
                    found.iter().map(|a| a.get_info().name).collect::<Vec<_>>().join(", ")
                ),
                (false, Adapters::Any) => unreachable!("an adapter was found"),
            })?;
        let info = adapter.get_info();
        let limits = adapter.limits();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("sifrc"),
            required_limits: limits.clone(),
            ..Default::default()
        }))
        .map_err(|e| format!("{}: cannot create a device: {e}", info.name))?;
        let failure = Arc::new(Mutex::new(None));
        let sink = failure.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            sink.lock().expect("not poisoned").get_or_insert(e.to_string());
        }));
        let sink = failure.clone();
        device.set_device_lost_callback(move |reason, msg| {
            sink.lock().expect("not poisoned").get_or_insert(format!("device lost ({reason:?}): {msg}"));
        });
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("plant.wgsl"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("plant"),
            layout: None,
            module: &module,
            entry_point: Some("run_jobs"),
            compilation_options: Default::default(),
            cache: None,
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            let e = e.to_string().split_whitespace().collect::<Vec<_>>().join(" ");
            return Err(format!("{}: plant.wgsl does not compile: {e}", info.name));
        }
        let max_binding =
            (limits.max_storage_buffer_binding_size as u64).min(limits.max_buffer_size).min(MAX_PART_BYTES);
        Ok(GpuBackend {
            device,
            queue,
            pipeline,
            info,
            max_binding,
            max_groups_per_dim: limits.max_compute_workgroups_per_dimension,
            failure,
        })
    }

    /// The same backend with parts of at most `bytes` per buffer (to exercise splitting).
    pub fn with_part_bytes(mut self, bytes: u64) -> Self {
        self.max_binding = bytes;
        self
    }

    fn check(&self) -> Result<()> {
        match self.failure.lock().expect("not poisoned").take() {
            Some(e) => Err(Error::Backend(format!("GPU {}: {e}", self.info.name))),
            None => Ok(()),
        }
    }

    fn storage(&self, label: &str, bytes: &[u8]) -> wgpu::Buffer {
        use wgpu::util::DeviceExt;
        // wgpu buffers may not be empty.
        let padded: &[u8] = if bytes.is_empty() { &[0; 4] } else { bytes };
        self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: padded,
            usage: wgpu::BufferUsages::STORAGE,
        })
    }

    /// Upload one part, dispatch it and queue the copy of its results to a mappable buffer.
    fn submit(&self, params: &PlantParams, part: &Part) -> wgpu::Buffer {
        use wgpu::util::DeviceExt;
        let result_bytes = (part.jobs.len() * std::mem::size_of::<JobResult>()) as u64;
        let uniform = self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("params"),
            contents: bytemuck::bytes_of(params),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let tables = self.storage("tables", bytemuck::cast_slice(&part.tables));
        let entries = self.storage("entries", bytemuck::cast_slice(&part.entries));
        let jobs = self.storage("jobs", bytemuck::cast_slice(&part.jobs));
        let groups = self.storage("groups", bytemuck::cast_slice(&part.groups));
        let results = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("results"),
            size: result_bytes,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: result_bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("plant"),
            layout: &self.pipeline.get_bind_group_layout(0),
            entries: &[&uniform, &tables, &entries, &jobs, &groups, &results]
                .iter()
                .enumerate()
                .map(|(k, b)| wgpu::BindGroupEntry { binding: k as u32, resource: b.as_entire_binding() })
                .collect::<Vec<_>>(),
        });
        let n = part.groups.len() as u32;
        let x = n.min(self.max_groups_per_dim);
        let mut encoder = self.device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_compute_pass(&Default::default());
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &bind, &[]);
            pass.dispatch_workgroups(x, n.div_ceil(x), 1);
        }
        encoder.copy_buffer_to_buffer(&results, 0, &staging, 0, result_bytes);
        self.queue.submit([encoder.finish()]);
        staging
    }

    /// Wait for a part's results and scatter them to their jobs' places in `out`.
    fn collect(&self, staging: wgpu::Buffer, ids: &[usize], out: &mut [JobResult]) -> Result<()> {
        let slice = staging.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| Error::Backend(format!("GPU {}: {e}", self.info.name)))?;
        self.check()?;
        rx.recv()
            .map_err(|e| Error::Backend(e.to_string()))?
            .map_err(|e| Error::Backend(format!("GPU {}: reading results: {e}", self.info.name)))?;
        {
            let bytes = slice.get_mapped_range().map_err(|e| Error::Backend(format!("GPU: {e}")))?;
            let results: &[JobResult] = bytemuck::cast_slice(&bytes);
            for (&id, r) in ids.iter().zip(results) {
                out[id] = *r;
            }
        }
        staging.unmap();
        Ok(())
    }
}

impl Backend for GpuBackend {
    fn name(&self) -> String {
        format!("gpu ({}, {:?})", self.info.name, self.info.backend)
    }

    fn run(&self, batch: &Batch) -> Result<Vec<JobResult>> {
        self.check()?;
        let mut out = vec![JobResult::default(); batch.jobs.len()];
        let mut in_flight = VecDeque::new();
        for part in partition(batch, self.max_binding) {
            in_flight.push_back((self.submit(&batch.params, &part), part.ids));
            if in_flight.len() >= IN_FLIGHT {
                let (staging, ids) = in_flight.pop_front().expect("non-empty");
                self.collect(staging, &ids, &mut out)?;
            }
        }
        for (staging, ids) in in_flight {
            self.collect(staging, &ids, &mut out)?;
        }
        Ok(out)
    }
}

/// A self-contained piece of a batch: its own tables (re-indexed), jobs in group order, and
/// where each job came from.
#[derive(Default)]
pub struct Part {
    pub tables: Vec<ArrivalTable>,
    pub entries: Vec<u32>,
    pub jobs: Vec<Job>,
    pub groups: Vec<Group>,
    pub ids: Vec<usize>,
}

/// Bytes of table `t`'s lanes and events.
fn table_words(t: &ArrivalTable) -> usize {
    t.len.iter().map(|&n| n as usize).sum::<usize>() + t.events_len as usize
}

impl Part {
    /// Copy table `t` of `batch` into this part; returns its new index.
    fn add_table(&mut self, batch: &Batch, t: &ArrivalTable) -> u32 {
        let mut table = *t;
        for l in 0..LANES {
            table.offset[l] = self.entries.len() as u32;
            let from = t.offset[l] as usize;
            self.entries.extend_from_slice(&batch.entries[from..from + t.len[l] as usize]);
        }
        table.events = self.entries.len() as u32;
        let from = t.events as usize;
        self.entries.extend_from_slice(&batch.entries[from..from + t.events_len as usize]);
        self.tables.push(table);
        self.tables.len() as u32 - 1
    }
}

/// Group jobs by table (longest horizon first within a table), `WORKGROUP` to a group, and cut
/// the groups into parts whose buffers each stay under `max_bytes`.
pub fn partition(batch: &Batch, max_bytes: u64) -> Vec<Part> {
    let mut order: Vec<usize> = (0..batch.jobs.len()).collect();
    order.sort_by_key(|&j| (batch.jobs[j].table, std::cmp::Reverse(batch.jobs[j].horizon)));
    let job_bytes = std::mem::size_of::<Job>().max(std::mem::size_of::<JobResult>()) as u64;
    let mut parts = vec![Part::default()];
    let mut k = 0;
    while k < order.len() {
        let table = batch.jobs[order[k]].table;
        let run = order[k..].iter().take_while(|&&j| batch.jobs[j].table == table).count();
        let t = &batch.tables[table as usize];
        let needs = 4 * table_words(t) as u64 + run as u64 * job_bytes;
        let part = parts.last_mut().expect("one part at least");
        let used = 4 * part.entries.len() as u64 + part.jobs.len() as u64 * job_bytes;
        if !part.jobs.is_empty() && used + needs > max_bytes {
            parts.push(Part::default());
        }
        let part = parts.last_mut().expect("one part at least");
        let new_table = part.add_table(batch, t);
        for chunk in order[k..k + run].chunks(WORKGROUP) {
            part.groups.push(Group {
                first: part.jobs.len() as u32,
                count: chunk.len() as u32,
                table: new_table,
                horizon: batch.jobs[chunk[0]].horizon,
            });
            for &j in chunk {
                part.jobs.push(Job { table: new_table, ..batch.jobs[j] });
                part.ids.push(j);
            }
        }
        k += run;
    }
    parts.retain(|p| !p.jobs.is_empty());
    parts
}
