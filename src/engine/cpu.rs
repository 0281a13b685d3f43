//! The CPU backend's plants: which one walks a batch (the lockstep kernel on the widest
//! instruction set the CPU runs, the portable one where it has none, or the scalar plant),
//! how a batch is cut into groups of candidates for it, and rayon over the groups.

use rayon::prelude::*;

use crate::engine::batch::{Backend, Batch};
use crate::engine::layout::*;
use crate::engine::lockstep::{Candidates, Slot, MAX_SLOTS};
use crate::engine::plant::run_job;
use crate::engine::simd::pair::Paired;
use crate::engine::simd::portable::Portable;
#[cfg(target_arch = "x86_64")]
use crate::engine::simd::x86::{Avx2, Avx512, Avx512Bw};
use crate::error::{Error, Result};

/// Which CPU plant walks a batch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernel {
    /// One job at a time (`plant.rs`).
    Scalar,
    /// 8 candidates in lockstep on plain arrays (any CPU).
    Portable,
    /// 8 candidates in lockstep (AVX2).
    Avx2,
    /// 16 candidates in lockstep (AVX-512F).
    Avx512,
    /// 32 candidates in lockstep on pairs of AVX-512F vectors: the shared work of a second is
    /// done once for twice the candidates (`simd/pair.rs`).
    Avx512x2,
    /// 32 candidates in lockstep in 16-bit lanes (AVX-512BW, the wide words in pairs of
    /// vectors) where a group's bounds allow (`narrow_fits`), else as `Avx512x2`.
    Avx512Bw,
}

/// The environment variable that picks the CPU plant (`scalar`, `portable`, `avx2`, `avx512`,
/// `avx512x2`, `avx512bw`; unset or `auto`: the widest the CPU runs).
pub const KERNEL_VAR: &str = "SIFRC_CPU_KERNEL";

impl Kernel {
    /// Narrowest first; the last one this CPU runs is the best.
    pub const ALL: [Kernel; 6] =
        [Kernel::Scalar, Kernel::Portable, Kernel::Avx2, Kernel::Avx512, Kernel::Avx512x2, Kernel::Avx512Bw];

    pub fn name(self) -> &'static str {
        match self {
            Kernel::Scalar => "scalar",
            Kernel::Portable => "portable",
            Kernel::Avx2 => "avx2",
            Kernel::Avx512 => "avx512",
            Kernel::Avx512x2 => "avx512x2",
            Kernel::Avx512Bw => "avx512bw",
        }
    }

    /// Whether this CPU runs the kernel.
    pub fn available(self) -> bool {
        match self {
            Kernel::Scalar | Kernel::Portable => true,
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2 => Avx2::detect().is_some(),
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 | Kernel::Avx512x2 => Avx512::detect().is_some(),
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512Bw => Avx512Bw::detect().is_some(),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The widest kernel this CPU runs.
    pub fn best() -> Kernel {
        Kernel::ALL.into_iter().rev().find(|k| k.available()).unwrap_or(Kernel::Portable)
    }

    /// The kernel `SIFRC_CPU_KERNEL` asks for, or the best one.
    pub fn from_env() -> std::result::Result<Kernel, String> {
        let Ok(value) = std::env::var(KERNEL_VAR) else { return Ok(Kernel::best()) };
        if value.is_empty() || value == "auto" {
            return Ok(Kernel::best());
        }
        let names = Kernel::ALL.map(Kernel::name).join(", ");
        let kernel = Kernel::ALL
            .into_iter()
            .find(|k| k.name() == value)
            .ok_or_else(|| format!("{KERNEL_VAR}={value}: not a CPU kernel (one of: auto, {names})"))?;
        if !kernel.available() {
            return Err(format!("{KERNEL_VAR}={value}: this CPU does not run {}", kernel.name()));
        }
        Ok(kernel)
    }

    /// The plant's speed on the bench batch on the 2-core machine (docs/benchmarks.md), for the
    /// estimate of how long a long command takes.
    pub fn isec_per_s(self) -> f64 {
        match self {
            Kernel::Scalar => 4.6e7,
            Kernel::Portable => 6.3e7,
            Kernel::Avx2 => 1.8e8,
            Kernel::Avx512 => 2.7e8,
            Kernel::Avx512x2 => 3.6e8,
            Kernel::Avx512Bw => 4.7e8,
        }
    }

    /// Candidates walked at once.
    pub fn width(self) -> usize {
        match self {
            Kernel::Scalar => 1,
            Kernel::Portable => 8,
            Kernel::Avx2 => 8,
            Kernel::Avx512 => 16,
            Kernel::Avx512x2 | Kernel::Avx512Bw => 32,
        }
    }

    /// The kernel for the group `jobs` of one table: the 16-bit one only where their bounds
    /// allow it.
    pub fn for_group(self, params: &PlantParams, table: &ArrivalTable, jobs: &[Job]) -> Kernel {
        if self == Kernel::Avx512Bw && !narrow_fits(params, table, jobs) {
            Kernel::Avx512x2
        } else {
            self
        }
    }

    /// The kernel for `n` candidates left over from full vectors of this one (0 < n < width):
    /// a single AVX-512 vector where they fit one, else this one with idle lanes from three
    /// candidates up, else the scalar plant. Measured (docs/benchmarks.md): a vector of three
    /// candidates already beats walking them one by one, on AVX-512 a part-full 16-lane vector
    /// beats a full 8-lane AVX2 one, and a pair of vectors with one idle is slower than one.
    fn for_remainder(self, n: usize) -> Kernel {
        if matches!(self, Kernel::Avx512x2 | Kernel::Avx512Bw) && n <= Kernel::Avx512.width() {
            Kernel::Avx512.for_remainder(n)
        } else if n >= 3 {
            self
        } else {
            Kernel::Scalar
        }
    }
}

/// Below this, a word of the 16-bit kernel's lanes is in bounds: a few of them summed (a
/// lane group's queue times its lanes, a time plus a parameter) stay below 65,535, where its
/// lanes saturate or wrap.
pub const NARROW_BOUND: u32 = 1 << 14;

/// Whether 16-bit lanes hold every narrow word of `jobs` (one table's) through their horizon:
/// every parameter (but `UNBOUNDED`), every word the jobs start from (but lane L's places and
/// the crossing ages, which are wide), their horizon, and all the vehicles they may hold at
/// once (their queues, entry queues and the table's arrivals) times the most lanes of a group.
pub fn narrow_fits(params: &PlantParams, table: &ArrivalTable, jobs: &[Job]) -> bool {
    let small = |x: u32| x < NARROW_BOUND;
    let parameters = bytemuck::cast_slice::<PlantParams, u32>(std::slice::from_ref(params));
    parameters.iter().all(|&x| small(x) || x == UNBOUNDED)
        && jobs.iter().all(|job| {
            let s = &job.state;
            let held = s.queue.iter().chain(&s.entry).fold(table.events_len as u64, |n, &q| n + q as u64);
            let words = [job.horizon, job.next_cycle, s.cycle_pos, s.cycle, s.walk, s.side, s.side_pos];
            let arrays = [&job.next_green[..], &s.green, &s.lefts, &s.sneaked, &s.cycle_max];
            held * (MOST_GROUP_LANES as u64) < NARROW_BOUND as u64
                && words.into_iter().all(small)
                && arrays.into_iter().flatten().all(|&x| small(x))
                && [s.ring_interval, s.ring_pos, s.ring_gap].into_iter().flatten().all(small)
        })
}

/// Run `jobs` with `kernel`, results into `out` (job order). Consecutive jobs of one table that
/// may share a vector (`walks_with`) walk together, in full vectors; the jobs left over of
/// consecutive tables (alike, not a field timing's, two or more of a table) share a vector, as
/// many tables as fit it (up to `MAX_SLOTS`): each table's arrivals are then walked for its
/// own lanes, which costs less than a vector of its own (docs/benchmarks.md).
pub fn run(
    kernel: Kernel,
    params: &PlantParams,
    tables: &[ArrivalTable],
    entries: &[u32],
    jobs: &[Job],
    out: &mut [JobResult],
) {
    let mut work: Vec<(Vec<Slot>, Kernel)> = Vec::new();
    let mut packed: Vec<Slot> = Vec::new();
    let (mut jobs, mut out) = (jobs, out);
    while !jobs.is_empty() {
        let same = |j: &Job| j.table == jobs[0].table && walks_with(j, &jobs[0]);
        let run = jobs.iter().take_while(|j| same(j)).count();
        let n = run.min(kernel.width());
        let (these, rest) = jobs.split_at(n);
        let (results, rest_out) = std::mem::take(&mut out).split_at_mut(n);
        let slot = Slot { jobs: these, out: results };
        // A single job walks faster alone (on the scalar plant) than in a shared vector.
        if n == kernel.width() || n == 1 || these[0].mode == MODE_FIELD {
            work.push(group(kernel, params, tables, vec![slot]));
        } else {
            let fits = |p: &[Slot]| {
                let lanes: usize = p.iter().map(|s| s.jobs.len()).sum();
                let first = &p[0].jobs[0];
                p.len() < MAX_SLOTS && lanes + n <= kernel.width() && walks_with(first, &these[0])
            };
            if !packed.is_empty() && !fits(&packed) {
                work.push(group(kernel, params, tables, std::mem::take(&mut packed)));
            }
            packed.push(slot);
        }
        (jobs, out) = (rest, rest_out);
    }
    if !packed.is_empty() {
        work.push(group(kernel, params, tables, packed));
    }
    work.into_par_iter().for_each(|(slots, k)| {
        let group = Candidates { params, tables, entries, slots };
        match k {
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 => Avx512::detect().expect("checked by Kernel::available").run(group),
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512x2 => Avx512::detect().expect("checked by Kernel::available").run(Paired(group)),
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512Bw => Avx512Bw::detect().expect("checked by Kernel::available").run(group),
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2 => Avx2::detect().expect("checked by Kernel::available").run(group),
            Kernel::Portable => Portable.run(group),
            _ => {
                for slot in group.slots {
                    for (job, r) in slot.jobs.iter().zip(slot.out) {
                        *r = run_job(params, tables, entries, job);
                    }
                }
            }
        }
    });
}

/// Whether jobs `a` and `b` (of one table or not) may share a vector: the kernel walks a
/// vector's jobs to one horizon, in one mode, taking the same measures.
fn walks_with(a: &Job, b: &Job) -> bool {
    (a.horizon, a.mode, a.measures) == (b.horizon, b.mode, b.measures)
}

/// The slots of one vector (`run`) with the kernel that walks them: one of fewer lanes where
/// they fit it (`for_remainder`), the 16-bit one only where every slot's bounds allow it.
fn group<'a, 'o>(
    kernel: Kernel,
    params: &PlantParams,
    tables: &[ArrivalTable],
    slots: Vec<Slot<'a, 'o>>,
) -> (Vec<Slot<'a, 'o>>, Kernel) {
    let lanes: usize = slots.iter().map(|s| s.jobs.len()).sum();
    let k = if lanes == kernel.width() { kernel } else { kernel.for_remainder(lanes) };
    let k = slots.iter().fold(k, |k, s| k.for_group(params, &tables[s.jobs[0].table as usize], s.jobs));
    (slots, k)
}

/// rayon over groups of jobs, each group walked by the lockstep plant of `lockstep.rs` (or,
/// where the kernel is `Scalar`, job by job by the plant of `plant.rs`): `cpu.rs`.
#[derive(Clone, Copy, Debug)]
pub struct CpuBackend {
    pub kernel: Kernel,
}

impl Default for CpuBackend {
    /// The widest kernel this CPU runs.
    fn default() -> CpuBackend {
        CpuBackend { kernel: Kernel::best() }
    }
}

impl CpuBackend {
    /// The kernel `SIFRC_CPU_KERNEL` names, else the widest this CPU runs.
    pub fn from_env() -> Result<CpuBackend> {
        Ok(CpuBackend { kernel: Kernel::from_env().map_err(Error::Usage)? })
    }
}

impl Backend for CpuBackend {
    fn name(&self) -> String {
        let plant = match self.kernel {
            Kernel::Scalar => "scalar plant".to_string(),
            k => format!("{} lockstep x{}", k.name(), k.width()),
        };
        format!("cpu (rayon, {} threads, {plant})", rayon::current_num_threads())
    }

    fn run_into(&self, batch: &Batch, out: &mut Vec<JobResult>) -> Result<()> {
        // The walks write every job's result, so a kept vector is not filled first: a rule
        // base's chunk of results is 280 MB, written once more for nothing.
        out.truncate(batch.jobs.len());
        out.resize(batch.jobs.len(), JobResult::default());
        run(self.kernel, &batch.params, &batch.tables, &batch.entries, &batch.jobs, out);
        Ok(())
    }
}
