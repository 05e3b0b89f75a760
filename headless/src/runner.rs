//! The child side of the runner protocol: read the request, render each scene, write raw outputs.

use crate::particles::{Particle, StorageReader};
use crate::protocol::{
    AdapterReport, FromWgpu, OutputFile, Request, Response, SceneOutcome, SceneRequest,
    SceneResponse, PROTOCOL_VERSION, REQUEST_ENV, RESPONSE_FILE,
};
use crate::{Exercise, Gpu, Simulation, Target};
use std::panic::{self, AssertUnwindSafe};
use std::path::Path;
use std::process::ExitCode;
use std::sync::{Arc, Mutex};

/// Where the last panic happened and what it said, recorded by the panic hook so that a student's
/// panic can be reported with its location.
static LAST_PANIC: Mutex<Option<(String, Option<String>)>> = Mutex::new(None);

/// What draws one scene into a target: the student's code, run under `catch_unwind`. Returns
/// the named outputs it wrote besides the image.
pub(crate) type Drawer =
    fn(&Gpu, &SceneRequest, &Target, &Path) -> std::io::Result<Vec<OutputFile>>;

/// The `main` of every exercise: `fn main() -> ExitCode { headless::run::<MyExercise>() }`.
///
/// Exit status 0 means the request was followed (whatever the student's code did in each scene);
/// anything else means the request could not be followed, and the harness reports why.
pub fn run<E: Exercise>() -> ExitCode {
    serve(draw_exercise::<E>)
}

/// The `main` of a particle simulation: `fn main() -> ExitCode { headless::run_simulation::<MySim>() }`.
pub fn run_simulation<S: Simulation>() -> ExitCode {
    serve(draw_simulation::<S>)
}

/// The request loop every `main` runs, with the scene drawer of its kind of exercise (also
/// `crate::sdf::run`, whose Rust is the framework's).
pub(crate) fn serve(draw: Drawer) -> ExitCode {
    let Some(request_path) = std::env::var_os(REQUEST_ENV) else {
        eprintln!(
            "This is a shader-kata exercise: the grader runs it and renders it offscreen.\n\
             Grade it with `cargo run -p harness -- check EXERCISE` (for example ex2) from the \
             course's root folder; it writes the images it rendered under target/kata/."
        );
        return ExitCode::from(2);
    };
    let request: Request = match std::fs::read(&request_path)
        .map_err(|e| e.to_string())
        .and_then(|bytes| serde_json::from_slice(&bytes).map_err(|e| e.to_string()))
    {
        Ok(request) => request,
        Err(e) => {
            eprintln!("cannot read the grader's request {request_path:?}: {e}");
            return ExitCode::from(3);
        }
    };
    if request.protocol != PROTOCOL_VERSION {
        eprintln!(
            "the grader speaks runner protocol {} but this build speaks {PROTOCOL_VERSION}",
            request.protocol
        );
        return ExitCode::from(3);
    }
    match follow(&request, draw) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("runner failed: {e}");
            ExitCode::from(3)
        }
    }
}

fn follow(request: &Request, draw: Drawer) -> std::io::Result<()> {
    let mut response = Response {
        protocol: PROTOCOL_VERSION,
        adapter: None,
        gpu_error: None,
        scenes: Vec::new(),
    };
    let gpu = match Gpu::new(&request.adapter, request.shader_dir.clone()) {
        Ok(gpu) => gpu,
        Err(e) => {
            response.gpu_error = Some(e.to_string());
            return write_response(&request.output_dir, &response);
        }
    };
    response.adapter = Some(AdapterReport::from_info(&gpu.adapter.get_info()));
    write_response(&request.output_dir, &response)?;

    // wgpu's default handler panics on a validation error; collect them instead, so that a
    // mistake in a pipeline becomes feedback rather than a crash.
    let gpu_errors = Arc::new(Mutex::new(Vec::<String>::new()));
    let sink = Arc::clone(&gpu_errors);
    gpu.device.on_uncaptured_error(Box::new(move |error| {
        sink.lock()
            .unwrap_or_else(|p| p.into_inner())
            .push(error.to_string());
    }));
    install_panic_recorder();

    for scene in &request.scenes {
        let outcome = render_scene(&gpu, scene, &request.output_dir, &gpu_errors, draw)?;
        response.scenes.push(SceneResponse {
            name: scene.name.clone(),
            outcome,
        });
        write_response(&request.output_dir, &response)?;
    }
    Ok(())
}

fn render_scene(
    gpu: &Gpu,
    scene: &SceneRequest,
    output_dir: &Path,
    gpu_errors: &Mutex<Vec<String>>,
    draw: Drawer,
) -> std::io::Result<SceneOutcome> {
    let target = Target::new(&gpu.device, scene.width, scene.height, scene.format);
    let drawn = panic::catch_unwind(AssertUnwindSafe(|| draw(gpu, scene, &target, output_dir)));
    gpu.device.poll(wgpu::Maintain::Wait);
    let errors_so_far =
        || std::mem::take(&mut *gpu_errors.lock().unwrap_or_else(|p| p.into_inner()));
    let outputs = match drawn {
        Ok(Ok(outputs)) => outputs,
        Ok(Err(io)) => return Err(io),
        Err(_) => return Ok(panicked(errors_so_far())),
    };
    let pixels = target.read_rgba8(&gpu.device, &gpu.queue);
    let file = format!("{}.rgba", scene.name);
    std::fs::write(output_dir.join(&file), pixels)?;
    Ok(SceneOutcome::Rendered {
        file,
        gpu_errors: errors_so_far(),
        outputs,
    })
}

/// The outcome of a scene whose code panicked, with what the panic hook recorded.
fn panicked(gpu_errors: Vec<String>) -> SceneOutcome {
    let (message, location) = LAST_PANIC
        .lock()
        .unwrap_or_else(|p| p.into_inner())
        .take()
        .unwrap_or_else(|| ("(no message)".to_string(), None));
    SceneOutcome::Panicked {
        message,
        location,
        gpu_errors,
    }
}

/// Writes one named output of a scene and describes it.
pub(crate) fn write_output(
    output_dir: &Path,
    scene: &str,
    name: &str,
    bytes: &[u8],
) -> std::io::Result<OutputFile> {
    let file = format!("{scene}.{name}.bin");
    std::fs::write(output_dir.join(&file), bytes)?;
    Ok(OutputFile {
        name: name.to_string(),
        file,
    })
}

fn draw_exercise<E: Exercise>(
    gpu: &Gpu,
    scene: &SceneRequest,
    target: &Target,
    output_dir: &Path,
) -> std::io::Result<Vec<OutputFile>> {
    let mut exercise = E::new(gpu, target);
    exercise.render(gpu, target, &scene.frame);
    let mut outputs = Vec::new();
    for name in &scene.outputs {
        if let Some(bytes) = exercise.output(gpu, name) {
            outputs.push(write_output(output_dir, &scene.name, name, &bytes)?);
        }
    }
    Ok(outputs)
}

/// Steps between waits for the GPU, so that a long run never queues unbounded work.
const STEPS_IN_FLIGHT: u32 = 256;

fn draw_simulation<S: Simulation>(
    gpu: &Gpu,
    scene: &SceneRequest,
    target: &Target,
    output_dir: &Path,
) -> std::io::Result<Vec<OutputFile>> {
    let Some(sim) = &scene.simulation else {
        return Err(std::io::Error::other(format!(
            "scene {} asks a simulation exercise for no simulation",
            scene.name
        )));
    };
    let bytes = std::fs::read(output_dir.join(&sim.initial))?;
    if bytes.len() != sim.count as usize * std::mem::size_of::<Particle>() {
        return Err(std::io::Error::other(
            "the initial particle file has the wrong size",
        ));
    }
    let particles: Vec<Particle> = bytemuck::pod_collect_to_vec(&bytes);
    let mut simulation = S::new(gpu, target, &particles, &sim.effects);
    let mut outputs = Vec::new();
    let size = bytes.len() as u64;
    let mut reader: Option<StorageReader> = None;
    for step in 1..=sim.steps {
        simulation.step(gpu, sim.dt);
        if sim.checkpoints.contains(&step) {
            let reader = reader.get_or_insert_with(|| StorageReader::new(&gpu.device, size));
            let state = reader.read(&gpu.device, &gpu.queue, simulation.particle_buffer());
            outputs.push(write_output(
                output_dir,
                &scene.name,
                &format!("step{step}"),
                &state,
            )?);
        } else if step % STEPS_IN_FLIGHT == 0 {
            gpu.device.poll(wgpu::Maintain::Wait);
        }
    }
    simulation.render(gpu, target);
    Ok(outputs)
}

/// Keeps the default panic output (the harness captures stderr) and also records the panic's
/// message and location for the response.
fn install_panic_recorder() {
    let default_hook = panic::take_hook();
    panic::set_hook(Box::new(move |info| {
        let message = if let Some(s) = info.payload().downcast_ref::<&str>() {
            (*s).to_string()
        } else if let Some(s) = info.payload().downcast_ref::<String>() {
            s.clone()
        } else {
            "(a panic without a message)".to_string()
        };
        let location = info
            .location()
            .map(|l| format!("{}:{}:{}", l.file(), l.line(), l.column()));
        *LAST_PANIC.lock().unwrap_or_else(|p| p.into_inner()) = Some((message, location));
        default_hook(info);
    }));
}

/// Replaces the response file atomically, so the harness never reads half a file.
fn write_response(output_dir: &Path, response: &Response) -> std::io::Result<()> {
    let json = serde_json::to_vec_pretty(response).map_err(std::io::Error::other)?;
    let partial = output_dir.join(format!("{RESPONSE_FILE}.partial"));
    std::fs::write(&partial, json)?;
    std::fs::rename(partial, output_dir.join(RESPONSE_FILE))
}
