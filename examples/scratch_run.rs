use poromix::{Params, Simulation};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mut p = Params::default();
    let perf = args.get(1).map(|s| s == "perfused").unwrap_or(false);
    if !perf { p.culture.traction = 0.0; p.culture.inflow_velocity = 0.0; }
    if args.get(2).map(|s| s=="kg2").unwrap_or(false) { p.cells.k_g = 1e-5; }
    if args.get(3).map(|s| s=="ic2").unwrap_or(false) { p.initial.a_n=0.05; p.initial.a_v=0.01; p.initial.a_q=0.01; p.initial.a_ecm=0.01; }
    if args.get(4).map(|s| s=="cthr").unwrap_or(false) { p.culture.c_ext = 1.6e-6; }
    let mut sim = Simulation::new(p).unwrap();
    let t0 = std::time::Instant::now();
    let mut its = 0; let mut maxit = 0;
    let r = sim.run_until(30.0, |s, r| { its += r.total_iterations; maxit = maxit.max(r.total_iterations);
        if s.steps() % 48 == 0 { let p = s.probe(); let sn = s.snapshot(); let aniso = sn.xi.iter().filter(|&&x| x==0).count();
          println!("t={:5.1} phi=[{:.3e} {:.3e} {:.3e} {:.3e}] c={:.3e} p={:.3e} u={:.3e} r={:.3e} xi={} aniso_nodes={} pL={:.3e} it={}", s.time_days(), p.phi[0],p.phi[1],p.phi[2],p.phi[3],p.c,p.p,p.u,p.r,p.xi, aniso, sn.p[sn.p.len()-1], r.total_iterations); } });
    println!("{:?} elapsed {:?} steps {} iters {} max {}", r.err(), t0.elapsed(), sim.steps(), its, maxit);
}
