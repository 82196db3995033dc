//! The renderer inside another wgpu app ([`EyeRenderer`]): after its first frame a frame makes no
//! GPU object, whatever the camera, preset or rhabdoms do (except that the first frame of a preset
//! with more samples a pixel than any before makes the facet pass's layers for them); a host's own device and a BGRA target
//! (what swapchains often are) get exactly the image `render` reads back; and encoding before
//! preparing is an error, not a panic.
// The host's device, target and readback here are the host's objects, not the renderer's.
#![allow(clippy::disallowed_methods)]

use placement::LensLayout;
use renderer::{
    Camera, EyeRenderer, Gpu, HashedRenderer, LensModel, Optics, Preset, Quality, RenderError,
    SamplePass, UploadedLayout, View,
};

fn default_layout() -> LensLayout {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/default.lens");
    LensLayout::read(std::path::Path::new(path)).unwrap()
}

fn view<'a>(camera: &'a Camera, optics: &'a Optics, quality: &'a Quality, size: u32) -> View<'a> {
    View {
        camera,
        optics,
        quality,
        width: size,
        height: size,
    }
}

/// The camera framing the eye, turned by `k` small steps.
fn orbit(layout: &LensLayout, k: usize) -> Camera {
    let framed = Camera::framing(layout, Camera::DEFAULT_FOV);
    let turn = framed.up * (0.05 * k as f64);
    let distance = framed.from.distance(framed.at);
    Camera::toward(
        framed.at,
        framed.from - framed.at + turn,
        distance,
        framed.fov,
    )
}

/// A device and queue the test opens itself, as a host application would, wrapped.
fn host_gpu() -> Gpu {
    let instance = wgpu::Instance::new(Gpu::instance_descriptor());
    let adapter = pollster::block_on(instance.request_adapter(&Default::default()))
        .unwrap_or_else(|e| panic!("this test needs a GPU adapter: {e}"));
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        required_limits: adapter.limits(),
        ..Default::default()
    }))
    .unwrap();
    Gpu::from_device(device, queue)
}

#[test]
fn frames_after_the_first_make_no_gpu_object() {
    let gpu = Gpu::new().unwrap_or_else(|e| panic!("this test needs a GPU adapter: {e}"));
    let layout = default_layout();
    let uploaded = UploadedLayout::new(&gpu, &layout, "default.lens").unwrap();
    let mut eye = EyeRenderer::new(&gpu);
    let (optics, without) = (Optics::DEFAULT, Optics::DEFAULT.without_rhabdoms());
    let fast = Preset::Fast.quality();
    let first = orbit(&layout, 0);
    let before = gpu.created();
    eye.render(&gpu, &uploaded, &view(&first, &optics, &fast, 96))
        .unwrap();
    assert!(gpu.created().since(&before).total() > 0);
    // The first `high` frame makes the facet layers for its 16 samples, once.
    let high = Preset::High.quality();
    eye.render(&gpu, &uploaded, &view(&first, &optics, &high, 96))
        .unwrap();
    let after_first = gpu.created();
    assert!(after_first.since(&before).textures > 1);
    // Moving, another preset, the rhabdoms off (the pupil's judging frame), read back or drawn
    // into the renderer's own texture only: nothing new.
    for k in 1..7 {
        let camera = orbit(&layout, k);
        let quality = [Preset::Fast, Preset::Balanced, Preset::High][k % 3].quality();
        let optics = if k % 2 == 0 { &optics } else { &without };
        let v = view(&camera, optics, &quality, 96);
        if k % 3 == 0 {
            eye.prepare(&gpu, &uploaded, &v, EyeRenderer::TEXTURE_FORMAT)
                .unwrap();
            let mut encoder = gpu.device.create_command_encoder(&Default::default());
            eye.encode(&mut encoder, eye.texture_view().unwrap())
                .unwrap();
            gpu.queue.submit([encoder.finish()]);
        } else {
            eye.render(&gpu, &uploaded, &v).unwrap();
        }
    }
    assert_eq!(gpu.created().since(&after_first), Default::default());
    // A new size makes its targets once, then no more.
    eye.render(&gpu, &uploaded, &view(&first, &optics, &fast, 64))
        .unwrap();
    let resized = gpu.created();
    assert!(resized.since(&after_first).textures > 0);
    eye.render(
        &gpu,
        &uploaded,
        &view(&orbit(&layout, 3), &optics, &fast, 64),
    )
    .unwrap();
    assert_eq!(gpu.created().since(&resized).total(), 0);
}

#[test]
fn a_hosts_device_and_bgra_target_get_the_image_render_reads_back() {
    let gpu = host_gpu();
    let layout = default_layout();
    let uploaded = UploadedLayout::new(&gpu, &layout, "default.lens").unwrap();
    let (camera, optics, quality) = (
        orbit(&layout, 1),
        Optics::DEFAULT,
        Preset::Balanced.quality(),
    );
    let size = 120;
    let v = view(&camera, &optics, &quality, size);
    let mut eye = EyeRenderer::new(&gpu);
    let frame = eye.render(&gpu, &uploaded, &v).unwrap();
    // The one-shot renderer draws the same pixels.
    let once = HashedRenderer::new(&gpu)
        .render_uploaded(&gpu, &uploaded, &v)
        .unwrap();
    assert!(frame.rgba == once.rgba && frame.lens_ids == once.lens_ids);
    assert!(frame.lens_ids.iter().any(|&id| id != renderer::NO_LENS));

    // The host's own BGRA target, drawn into from the host's encoder.
    let format = wgpu::TextureFormat::Bgra8UnormSrgb;
    let target = gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("host target"),
        size: wgpu::Extent3d {
            width: size,
            height: size,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let row = (4 * size).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
    let readback = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("host readback"),
        size: (row * size) as u64,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    eye.prepare(&gpu, &uploaded, &v, format).unwrap();
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    eye.encode(&mut encoder, &target.create_view(&Default::default()))
        .unwrap();
    encoder.copy_texture_to_buffer(
        target.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &readback,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: Some(size),
            },
        },
        target.size(),
    );
    gpu.queue.submit([encoder.finish()]);
    readback
        .slice(..)
        .map_async(wgpu::MapMode::Read, |r| r.unwrap());
    gpu.device
        .poll(wgpu::PollType::Wait {
            submission_index: None,
            timeout: None,
        })
        .unwrap();
    let bgra = readback.slice(..).get_mapped_range().unwrap();
    let mut worst = 0u8;
    for y in 0..size as usize {
        for x in 0..size as usize {
            let host = &bgra[y * row as usize + 4 * x..][..4];
            let ours = &frame.rgba[4 * (y * size as usize + x)..][..4];
            for (h, o) in [host[2], host[1], host[0]].iter().zip(ours) {
                worst = worst.max(h.abs_diff(*o));
            }
        }
    }
    assert!(worst <= 1, "the host's target differs by {worst} levels");
}

#[test]
fn encoding_before_preparing_is_an_error() {
    let gpu = Gpu::new().unwrap_or_else(|e| panic!("this test needs a GPU adapter: {e}"));
    let eye = EyeRenderer::new(&gpu);
    assert!(eye.texture().is_none());
    let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: None,
        size: wgpu::Extent3d {
            width: 8,
            height: 8,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: EyeRenderer::TEXTURE_FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
        view_formats: &[],
    });
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    let refused = eye.encode(&mut encoder, &texture.create_view(&Default::default()));
    assert!(matches!(refused, Err(RenderError::NotPrepared)));
}

#[test]
fn bands_drawn_one_after_another_make_up_the_whole_frame() {
    let gpu = Gpu::new().unwrap_or_else(|e| panic!("this test needs a GPU adapter: {e}"));
    let layout = default_layout();
    let uploaded = UploadedLayout::new(&gpu, &layout, "default.lens").unwrap();
    let camera = orbit(&layout, 2);
    let optics = Optics::DEFAULT;
    for preset in [Preset::Balanced, Preset::High] {
        let quality = preset.quality();
        let v = view(&camera, &optics, &quality, 90);
        let mut eye = EyeRenderer::new(&gpu);
        let whole = eye.render(&gpu, &uploaded, &v).unwrap();
        // Another camera drawn first, so that nothing of the whole frame is left to show through.
        let other = orbit(&layout, 5);
        eye.render(&gpu, &uploaded, &view(&other, &optics, &quality, 90))
            .unwrap();
        eye.prepare(&gpu, &uploaded, &v, EyeRenderer::TEXTURE_FORMAT)
            .unwrap();
        for rows in [0..7, 7..40, 40..41, 41..200] {
            let mut encoder = gpu.device.create_command_encoder(&Default::default());
            eye.encode_rows(&mut encoder, eye.texture_view().unwrap(), rows)
                .unwrap();
            gpu.queue.submit([encoder.finish()]);
        }
        let banded = eye.read(&gpu).unwrap();
        assert!(
            banded.rgba == whole.rgba,
            "{preset:?}: the bands' colours differ"
        );
        assert!(banded.lens_ids == whole.lens_ids && banded.tests == whole.tests);
    }
}

#[test]
fn one_sample_a_pixel_then_the_supersampled_pixels_make_up_the_whole_frame() {
    let gpu = Gpu::new().unwrap_or_else(|e| panic!("this test needs a GPU adapter: {e}"));
    let layout = default_layout();
    let uploaded = UploadedLayout::new(&gpu, &layout, "default.lens").unwrap();
    let camera = orbit(&layout, 2);
    let facet = Optics {
        lens: LensModel::Facet(placement::FacetLens::DROSOPHILA),
        ..Optics::DEFAULT
    };
    for (preset, optics) in [
        (Preset::Balanced, Optics::DEFAULT),
        (Preset::High, Optics::DEFAULT),
        (Preset::Balanced, facet),
    ] {
        let quality = preset.quality();
        let v = view(&camera, &optics, &quality, 90);
        let mut eye = EyeRenderer::new(&gpu);
        let whole = eye.render(&gpu, &uploaded, &v).unwrap();
        let draw = |eye: &mut EyeRenderer, pass, bands: &[(u32, u32)]| {
            eye.set_sample_pass(&gpu, pass).unwrap();
            for &(start, end) in bands {
                let mut encoder = gpu.device.create_command_encoder(&Default::default());
                eye.encode_rows(&mut encoder, eye.texture_view().unwrap(), start..end)
                    .unwrap();
                gpu.queue.submit([encoder.finish()]);
            }
        };
        // The first pass alone is another image (the outlines take one sample there)...
        eye.prepare(&gpu, &uploaded, &v, EyeRenderer::TEXTURE_FORMAT)
            .unwrap();
        draw(&mut eye, SamplePass::First, &[(0, 90)]);
        let first = eye.read(&gpu).unwrap();
        let differ = first
            .rgba
            .iter()
            .zip(&whole.rgba)
            .filter(|(a, b)| a != b)
            .count();
        assert!(differ > 100, "{preset:?}: {differ} bytes differ");
        // ...which the second pass completes to the whole frame, drawn whole or in bands.
        for bands in [vec![(0, 90)], vec![(0, 7), (7, 40), (40, 41), (41, 200)]] {
            eye.prepare(&gpu, &uploaded, &v, EyeRenderer::TEXTURE_FORMAT)
                .unwrap();
            draw(&mut eye, SamplePass::First, &bands);
            draw(&mut eye, SamplePass::Supersampled, &bands);
            let two = eye.read(&gpu).unwrap();
            assert!(two.rgba == whole.rgba, "{preset:?}: the colours differ");
            assert!(two.lens_ids == whole.lens_ids && two.tests == whole.tests);
            // The disk tests add up over the facet layers though the second pass draws all but
            // the first.
            assert!(
                two.disk_tests == whole.disk_tests,
                "{preset:?}: the disk tests differ"
            );
        }
    }
}
