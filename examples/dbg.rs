use sifrc::{arrivals::generate_day, day::run_day, engine::CpuBackend, scenario::Scenario};
fn main() {
    let args: Vec<f64> = std::env::args().skip(1).map(|a| a.parse().unwrap()).collect();
    let mut scn = Scenario::builtin();
    for (i, a) in scn.approaches.iter_mut().enumerate() {
        for x in a.arrivals.iter_mut() { *x *= args[0]; }
        if i % 2 == 0 { let l = args[1]; let d = a.left[0]-l; for k in 0..a.left.len() { a.left[k]=l; a.through[k]+=d; } }
    }
    let arr = generate_day(&scn, 1);
    for g in [56u32, 60, 66, 70] {
    let plan = scn.check_green(g).unwrap();
    let day = run_day(&scn, &arr, &CpuBackend, |_, _| Ok(plan)).unwrap();
    let s = sifrc::report::summarize(&scn, &day);
    let q: Vec<u32> = day.iter().step_by(4).map(|p| p.result.end.queue.iter().sum()).collect();
    println!("g={} delay {:.0} veh.h avg {:.1} maxsqs {} {:?}", g, s.total_delay_veh_h, s.avg_delay_s_per_veh, s.max_sqs, q);
    }
}
