//! The time of each step of the `cnn` method's front plan on the fast
//! path (`fused::cnn`: the input grid, every layer, the expansion; the
//! other steps as the fast backend runs them, by their twins), on the
//! buffers a full run leaves, and of the whole frame: the minimum, first
//! quartile and median of each. On a noisy shared machine the minimum is
//! the steadiest figure.
//!
//!     cargo run --release --example cnn_steps -- [METHOD] [WIDTH] [RUNS]
//!
//! METHOD defaults to cnn (any method runs; only cnn's steps take the
//! fast forms here), WIDTH to 640 (height 9/16 of it), RUNS to 200;
//! RAYON_NUM_THREADS sets the threads.

mod support;

use groundseg::kernels::Kernel;
use groundseg::methods::Role;
use groundseg::{Engine, Family, FloorModel, Method, Output, Params};
use std::time::Instant;

fn main() -> std::process::ExitCode {
    support::exit(run)
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = support::Args::parse("RUNS", 200)?;
    if std::env::args().len() < 2 {
        args.method = "cnn".into();
    }
    let (width, height) = args.size();
    let scene = groundseg::scene::render_default(2, (width, height), (640, 360))?;
    let params = Params::default();
    let method = Method::parse(&args.method)?;
    let mut reference_engine = Engine::reference(params.clone())?;
    let mut reference = FloorModel::new(params.bottom_history as usize);
    reference_engine.observe_bottom(&mut reference, &scene.bottom, &Family::BOTTOM)?;
    let buffers = reference_engine.all_buffers(&scene.front, &reference, method)?;
    let plan = reference_engine
        .plan(width, height, Role::Front(method))?
        .clone();
    let mut total = 0.0;
    for (i, step) in plan.steps.iter().enumerate() {
        let inputs: Vec<&[u32]> = step
            .inputs()
            .iter()
            .map(|&b| buffers[b].as_slice())
            .collect();
        let mut out = buffers[step.output()].clone();
        let mut ms = Vec::with_capacity(args.count);
        for _ in 0..args.count {
            let start = Instant::now();
            match step.kernel {
                Kernel::Conv => groundseg::fused::cnn::run(
                    &step.typed(),
                    inputs[0],
                    inputs[1],
                    inputs[2],
                    &mut out,
                ),
                Kernel::CnnInput => {
                    groundseg::fused::cnn::input(&step.typed(), inputs[0], inputs[1], &mut out)
                }
                Kernel::CnnExpand => {
                    groundseg::fused::cnn::expand(&step.typed(), inputs[0], &mut out)
                }
                _ => step.kernel.run_twin(&step.params, &inputs, &mut out),
            }
            ms.push(start.elapsed().as_secs_f64() * 1e3);
        }
        if out != buffers[step.output()] {
            return Err(format!("step {i} ({}): not the reference's words", step.label).into());
        }
        ms.sort_by(f64::total_cmp);
        total += ms[0];
        println!(
            "{}",
            support::summary(&format!("{i:02} {}", step.label), ms)
        );
    }
    println!("sum of the steps' minima: {total:.2} ms");
    let mut fast = Engine::fast(params.clone())?;
    let mut ms = Vec::with_capacity(args.count);
    for _ in 0..args.count {
        let start = Instant::now();
        std::hint::black_box(fast.segment(&scene.front, &reference, method, Output::MASK)?);
        ms.push(start.elapsed().as_secs_f64() * 1e3);
    }
    let what = format!("frame {} {width}x{height}", args.method);
    println!("{}", support::summary(&what, ms));
    Ok(())
}
