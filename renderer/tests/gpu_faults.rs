//! GPU faults are errors with a clear message, never panics (needs an adapter: llvmpipe does).

use placement::{bake_mesh, procedural, BakeOptions, LensLayout};
use renderer::{Camera, Gpu, HashedRenderer, Optics, Quality, RenderError, UvGridRenderer};
use std::path::Path;

fn gpu_with(lower: impl FnOnce(&mut wgpu::Limits)) -> Gpu {
    Gpu::from_instance_with_limits(
        &wgpu::Instance::new(Gpu::instance_descriptor()),
        None,
        lower,
    )
    .unwrap_or_else(|e| panic!("these tests need a GPU adapter: {e}"))
}

fn default_layout() -> LensLayout {
    LensLayout::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/default.lens")).unwrap()
}

fn draw(
    gpu: &Gpu,
    layout: &LensLayout,
    size: u32,
    quality: &Quality,
) -> Result<renderer::Frame, RenderError> {
    HashedRenderer::new(gpu).render(
        gpu,
        layout,
        "default.lens",
        &Camera::framing(layout, 30.0),
        &Optics::DEFAULT,
        quality,
        size,
        size,
    )
}

#[test]
fn a_gpu_whose_storage_bindings_are_too_small_refuses_the_layout_naming_the_limit() {
    let layout = default_layout();
    let lenses = layout.section_bytes(placement::Section::Lenses).len() as u64;
    let gpu = gpu_with(|limits| limits.max_storage_buffer_binding_size = lenses / 2);
    let error = draw(&gpu, &layout, 64, &Quality::DEFAULT)
        .err()
        .expect("refused");
    let message = error.to_string();
    assert!(matches!(error, RenderError::TooLarge { .. }), "{message}");
    for part in [
        "default.lens".to_string(),
        "lenses section".to_string(),
        format!("{lenses} bytes"),
        format!("storage binding limit of {} bytes", lenses / 2),
    ] {
        assert!(message.contains(&part), "'{part}' in: {message}");
    }
    // With the adapter's own limits the same layout renders.
    assert!(draw(&gpu_with(|_| {}), &layout, 64, &Quality::DEFAULT).is_ok());
}

#[test]
fn an_image_larger_than_the_gpu_draws_is_refused_and_so_is_an_empty_one() {
    let layout = default_layout();
    let gpu = gpu_with(|limits| limits.max_texture_dimension_2d = 256);
    let error = draw(&gpu, &layout, 512, &Quality::DEFAULT)
        .err()
        .expect("refused");
    assert!(
        error.to_string().contains(
            "a 512x512 image is more than this GPU draws in one pass: 1 to 256 pixels a side"
        ),
        "{error}"
    );
    let error = draw(&gpu, &layout, 0, &Quality::DEFAULT)
        .err()
        .expect("refused");
    assert!(
        matches!(error, RenderError::ImageSize { width: 0, .. }),
        "{error}"
    );
    assert!(draw(&gpu, &layout, 256, &Quality::DEFAULT).is_ok());
}

#[test]
fn a_device_lost_before_a_render_is_an_error_and_so_is_every_render_after() {
    let gpu = gpu_with(|_| {});
    let layout = default_layout();
    assert!(draw(&gpu, &layout, 64, &Quality::DEFAULT).is_ok());
    gpu.device.destroy();
    for _ in 0..2 {
        let error = draw(&gpu, &layout, 64, &Quality::DEFAULT)
            .err()
            .expect("no device, no frame");
        assert!(matches!(error, RenderError::DeviceLost(_)), "{error}");
        assert!(error.to_string().contains("device was lost"), "{error}");
    }
    let uv = UvGridRenderer::new(&gpu);
    let error = uv
        .render(
            &gpu,
            &layout,
            "default.lens",
            &Camera::framing(&layout, 30.0),
            &Optics::DEFAULT,
            &Quality::DEFAULT,
            None,
            64,
            64,
        )
        .err()
        .expect("no device, no frame");
    assert!(matches!(error, RenderError::DeviceLost(_)), "{error}");
}

#[test]
fn a_device_lost_during_a_render_is_an_error_not_a_panic_or_a_hang() {
    let gpu = gpu_with(|_| {});
    let layout = bake_mesh(
        &procedural::hemisphere(1.0, 48, 96),
        &BakeOptions::DEFAULT.with_count(5_000),
        &mut |_| {},
    )
    .unwrap()
    .layout;
    let heavy = renderer::Preset::High.quality();
    std::thread::scope(|s| {
        s.spawn(|| {
            std::thread::sleep(std::time::Duration::from_millis(300));
            gpu.device.destroy();
        });
        // Seconds of work on llvmpipe: the device goes while it is queued or running.
        let started = std::time::Instant::now();
        let result = draw(&gpu, &layout, 512, &heavy);
        eprintln!(
            "after {:.2} s: {:?}",
            started.elapsed().as_secs_f64(),
            result.as_ref().err().map(|e| e.to_string())
        );
        match result {
            Err(RenderError::DeviceLost(_)) | Err(RenderError::Gpu(_)) => {}
            Err(other) => panic!("unexpected error: {other}"),
            Ok(_) => panic!("a frame came back from a destroyed device"),
        }
    });
    assert!(gpu.lost().is_some(), "the loss was recorded");
}

#[test]
fn a_validation_error_inside_a_render_is_an_error_not_a_panic() {
    let gpu = gpu_with(|_| {});
    let result = gpu.scoped(|| {
        // Mapping for reading is not allowed together with storage use.
        #[allow(clippy::disallowed_methods)]
        let _invalid = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("invalid"),
            size: 16,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        Ok(())
    });
    assert!(
        matches!(result, Err(RenderError::Gpu(_))),
        "caught as a GPU error: {result:?}"
    );
    // Every scope was popped: the next render works.
    draw(&gpu, &default_layout(), 16, &Quality::DEFAULT).expect("renders after the caught error");
}
