//! A region of the window painted from a picture of itself while its shapes stay the same
//! (the Modes panel). egui paints every shape of every frame; on a software rasteriser
//! (llvmpipe, on a machine without a GPU) the Modes panel's text and plots cost about 10 ms
//! a frame, against issue 22's goal of 2. While the region's shapes are the ones of the
//! frame before (paused, the pointer elsewhere, a mode swinging in the cutaway), they are
//! drawn once into a texture by egui's own renderer over the frame's clear colour (what lies
//! under the panel: panels are not filled), and the frame copies that texture in their
//! place: one opaque triangle, as the 3D view's picture is shown, where egui's own textured
//! quad would cost a blended, filtered sample per pixel. egui keeps no such picture (it
//! tessellates and rasterises all of it every frame, by design), hence this.
//!
//! The region is still laid out every frame, so hover and clicks work as before; only its
//! painting is replaced. While its shapes change from frame to frame (playing, scrubbing), the
//! picture shows the frame before's, drawn every other frame: the region is a frame or two late
//! and is shaded half as often. It is painted live when it holds a paint callback or a
//! transform, and on a frame whose pixel scale or font atlas size is not the frame before's
//! (only the glyphs of a frame already painted are sure to be in the renderer's atlas, so a
//! picture is only ever drawn from such a frame's shapes).
//! `HYDROPOS_RETAINED=0` paints it live always (to compare; `cargo bench --bench window`).

use eframe::egui::{self, epaint::ClippedShape, layers::ShapeIdx, LayerId};
use eframe::egui_wgpu;
use hydropos_render::blit::Blit;

/// Where a region's shapes are: their layer and the range of their indices in it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Region {
    pub layer: LayerId,
    pub start: usize,
    pub end: usize,
}

impl Region {
    /// Runs `add` and returns the region of the shapes it painted into `ui`'s layer.
    pub fn around<R>(ui: &mut egui::Ui, add: impl FnOnce(&mut egui::Ui) -> R) -> (R, Self) {
        let layer = ui.layer_id();
        let next = |ui: &egui::Ui| {
            ui.ctx()
                .graphics(|g| g.get(layer).map_or(0, |l| l.next_idx().0))
        };
        let start = next(ui);
        let r = add(ui);
        let end = next(ui);
        (r, Self { layer, start, end })
    }
}

/// What a picture is a picture of: the shapes, at a pixel scale, against a font atlas size,
/// over a colour.
#[derive(PartialEq)]
struct Key {
    shapes: Vec<ClippedShape>,
    pixels_per_point: f32,
    atlas: [usize; 2],
    clear: egui::Color32,
}

/// The GPU side, kept in egui-wgpu's callback resources: the picture and the blit that
/// shows it ([`hydropos_render::blit`]: opaque, one triangle, the bytes copied as they are).
struct PictureGpu {
    blit: Blit,
    format: wgpu::TextureFormat,
    /// The picture, its view and its bind group, at a size \[pixels\].
    picture: Option<(wgpu::TextureView, wgpu::BindGroup, [u32; 2])>,
}

impl PictureGpu {
    fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        Self {
            blit: Blit::new(device, format),
            format,
            picture: None,
        }
    }

    /// The picture's view at `size`, made anew if it had another size.
    fn view(&mut self, device: &wgpu::Device, size: [u32; 2]) -> wgpu::TextureView {
        if let Some((view, _, s)) = &self.picture {
            if *s == size {
                return view.clone();
            }
        }
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("retained region"),
            size: wgpu::Extent3d {
                width: size[0],
                height: size[1],
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            // the format egui's pipeline draws into, so its renderer can draw here
            format: self.format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let bind = self.blit.bind(device, &view);
        self.picture = Some((view.clone(), bind, size));
        view
    }
}

/// The frame's paint callback that shows the picture in the region's place.
struct ShowPicture;

impl egui_wgpu::CallbackTrait for ShowPicture {
    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        if let Some(g) = resources.get::<PictureGpu>() {
            if let Some((_, bind, _)) = &g.picture {
                g.blit.draw(pass, bind);
            }
        }
    }
}

/// A region's picture, kept across frames.
#[derive(Default)]
pub struct Retained {
    /// The region's shapes the frame before.
    last: Option<Key>,
    /// The picture: where it goes on the window (x, y, width, height \[pixels\]) and what
    /// it shows.
    picture: Option<([u32; 4], Shows)>,
    /// This frame's region came from the picture.
    pub from_picture: bool,
}

/// What the picture shows, against the frame before's shapes (`Retained::last`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Shows {
    /// Those shapes.
    Last,
    /// Older ones, drawn the frame before from the shapes of the frame before that (shown
    /// once more, it is let go: a picture is then due again).
    Older,
}

/// What a frame does with the region.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Plan {
    /// Paints its shapes as they are.
    Live,
    /// Draws this frame's shapes (the same as the frame before's) into the picture, shows it.
    DrawNow,
    /// Draws the frame before's shapes into the picture, shows it (the region changes from
    /// frame to frame: it is shown a frame late, and drawn every other frame).
    DrawLast,
    /// Shows the picture as it is.
    Show,
}

/// The frame's plan: `same`, its shapes are the frame before's; `last_drawable`, the frame
/// before's shapes can be drawn into a picture; `shows`, what the picture shows.
fn plan(same: bool, last_drawable: bool, shows: Option<Shows>) -> Plan {
    match (same, shows) {
        (_, _) if !last_drawable => Plan::Live,
        (true, Some(Shows::Last)) => Plan::Show,
        (true, _) => Plan::DrawNow,
        (false, Some(Shows::Older)) => Plan::Show,
        (false, _) => Plan::DrawLast,
    }
}

/// What the picture shows after a frame of `plan` (it showed `shows`).
fn shows_after(plan: Plan, shows: Option<Shows>) -> Option<Shows> {
    match plan {
        Plan::Live => None,
        Plan::DrawNow => Some(Shows::Last),
        Plan::DrawLast => Some(Shows::Older),
        // shown once more: a picture of older shapes is then due again
        Plan::Show if shows == Some(Shows::Older) => None,
        Plan::Show => shows,
    }
}

/// Whether pictures are used (`HYDROPOS_RETAINED=0`: never).
pub fn enabled() -> bool {
    std::env::var("HYDROPOS_RETAINED").map_or(true, |v| v != "0")
}

impl Retained {
    /// After the frame's layout: paints `region` from its picture. While its shapes are the
    /// frame before's the picture shows them, drawn once; while they change from frame to
    /// frame (playing), it shows the frame before's, drawn every other frame, so the region is
    /// a frame or two late and costs half. Its glyphs are always ones the renderer has: those
    /// of a frame already painted. `clear` is what lies under the region: the frame's clear
    /// colour (the panels are not filled).
    pub fn apply(
        &mut self,
        ctx: &egui::Context,
        render: Option<&egui_wgpu::RenderState>,
        region: Option<Region>,
        clear: egui::Color32,
    ) {
        self.from_picture = false;
        let (Some(render), Some(region)) = (render, region) else {
            self.last = None;
            self.picture = None;
            return;
        };
        let shapes: Vec<ClippedShape> = ctx.graphics(|g| {
            g.get(region.layer).map_or_else(Vec::new, |l| {
                l.all_entries()
                    .skip(region.start)
                    .take(region.end.saturating_sub(region.start))
                    .cloned()
                    .collect()
            })
        });
        let key = Key {
            shapes,
            pixels_per_point: ctx.pixels_per_point(),
            atlas: ctx.fonts(|f| f.font_image_size()),
            clear,
        };
        let window = ctx.viewport_rect();
        // the frame before's shapes are drawn now against this frame's pixel scale and font
        // atlas (tessellation scales the glyphs' places by the atlas's size): both unchanged
        let last = self
            .last
            .as_ref()
            .filter(|l| l.pixels_per_point == key.pixels_per_point && l.atlas == key.atlas)
            .and_then(|l| drawable(l, window).map(|px| (l, px)));
        let same = self.last.as_ref() == Some(&key);
        let shows = self.picture.map(|(_, s)| s);
        let plan = plan(same, last.is_some(), shows);
        let px = match (plan, last) {
            (Plan::DrawNow | Plan::DrawLast, Some((last, px))) => {
                draw(ctx, render, last, px);
                Some(px)
            }
            (Plan::Show, _) => self.picture.map(|(px, _)| px),
            // live (a plan to draw has the frame before's shapes: `plan`)
            _ => None,
        };
        self.picture = px.zip(shows_after(plan, shows));
        let ppp = key.pixels_per_point;
        self.last = Some(key);
        let Some(px) = px else { return };
        let rect = egui::Rect::from_min_size(
            egui::pos2(px[0] as f32, px[1] as f32) / ppp,
            egui::vec2(px[2] as f32, px[3] as f32) / ppp,
        );
        ctx.graphics_mut(|g| {
            let list = g.entry(region.layer);
            for i in region.start..region.end {
                list.reset_shape(ShapeIdx(i));
            }
            list.set(
                ShapeIdx(region.start),
                rect,
                egui::Shape::Callback(egui_wgpu::Callback::new_paint_callback(rect, ShowPicture)),
            );
        });
        self.from_picture = true;
    }
}

/// Where a key's picture goes, if it can be drawn into one: not with a paint callback in it
/// (which draws on its own), nor a transform (applied after the pixel grid), nor nothing.
fn drawable(key: &Key, window: egui::Rect) -> Option<[u32; 4]> {
    let live = key.shapes.iter().any(|c| {
        matches!(c.shape, egui::Shape::Callback(_))
            || c.transform_after_tessellation != egui::emath::TSTransform::IDENTITY
    });
    pixel_rect(key, window).filter(|_| !live)
}

/// Draws the key's shapes into the picture at `px` (x, y, width, height \[pixels\]) over
/// its clear colour, with egui's own renderer.
fn draw(ctx: &egui::Context, render: &egui_wgpu::RenderState, key: &Key, px: [u32; 4]) {
    let ppp = key.pixels_per_point;
    let origin = egui::vec2(px[0] as f32, px[1] as f32) / ppp;
    let shapes: Vec<ClippedShape> = key
        .shapes
        .iter()
        .map(|c| {
            let mut shape = c.shape.clone();
            shape.translate(-origin);
            ClippedShape {
                clip_rect: c.clip_rect.translate(-origin),
                shape,
                ..c.clone()
            }
        })
        .collect();
    let jobs = ctx.tessellate(shapes, ppp);
    let device = &render.device;
    let mut renderer = render.renderer.write();
    if renderer.callback_resources.get::<PictureGpu>().is_none() {
        let gpu = PictureGpu::new(device, render.target_format);
        renderer.callback_resources.insert(gpu);
    }
    let Some(view) = renderer
        .callback_resources
        .get_mut::<PictureGpu>()
        .map(|g| g.view(device, [px[2], px[3]]))
    else {
        return;
    };
    let screen = egui_wgpu::ScreenDescriptor {
        size_in_pixels: [px[2], px[3]],
        pixels_per_point: ppp,
    };
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("retained region"),
    });
    // the buffers' writes go with this submit, before the frame's own (the queue keeps
    // their order), so the frame's pass finds its own data in them
    let extra = renderer.update_buffers(device, &render.queue, &mut encoder, &jobs, &screen);
    // the clear colour as the target stores it (an sRGB target takes it linear)
    let c = if render.target_format.is_srgb() {
        egui::Rgba::from(key.clear).to_array()
    } else {
        key.clear.to_normalized_gamma_f32()
    };
    {
        let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("retained region"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color {
                        r: f64::from(c[0]),
                        g: f64::from(c[1]),
                        b: f64::from(c[2]),
                        a: 1.0,
                    }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        let mut pass = pass.forget_lifetime();
        renderer.render(&mut pass, &jobs, &screen);
    }
    render
        .queue
        .submit(extra.into_iter().chain(std::iter::once(encoder.finish())));
}

/// The pixels the key's shapes cover (each inside its clip), on the window.
fn pixel_rect(key: &Key, window: egui::Rect) -> Option<[u32; 4]> {
    let covered = key
        .shapes
        .iter()
        .map(|c| c.shape.visual_bounding_rect().intersect(c.clip_rect))
        .filter(|r| r.is_positive())
        .fold(egui::Rect::NOTHING, |a, r| a.union(r))
        .intersect(window);
    if !covered.is_positive() {
        return None;
    }
    let ppp = key.pixels_per_point;
    let x0 = (covered.min.x * ppp).floor().max(0.0);
    let y0 = (covered.min.y * ppp).floor().max(0.0);
    let x1 = (covered.max.x * ppp).ceil();
    let y1 = (covered.max.y * ppp).ceil();
    Some([x0 as u32, y0 as u32, (x1 - x0) as u32, (y1 - y0) as u32])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(shapes: Vec<ClippedShape>, pixels_per_point: f32) -> Key {
        Key {
            shapes,
            pixels_per_point,
            atlas: [0, 0],
            clear: hydropos_palette::ui::PANEL_ON_CLEAR,
        }
    }

    fn clipped(clip: egui::Rect, shape: egui::Shape) -> ClippedShape {
        ClippedShape {
            clip_rect: clip,
            shape,
            transform_after_tessellation: egui::emath::TSTransform::IDENTITY,
        }
    }

    #[test]
    fn a_still_region_is_drawn_once_and_a_changing_one_every_other_frame() {
        // frames of (same as the frame before?) with the picture's state carried along
        let mut shows = None;
        let mut plans = Vec::new();
        for same in [
            false, true, true, true, false, false, false, false, false, true, true,
        ] {
            let p = plan(same, true, shows);
            shows = shows_after(p, shows);
            plans.push(p);
        }
        use Plan::*;
        assert_eq!(
            plans,
            [
                // a change, then still: drawn once as it is, then shown
                DrawLast, DrawNow, Show, Show,
                // changing: drawn every other frame, a frame late
                DrawLast, Show, DrawLast, Show, DrawLast,
                // still again: drawn as it is now, then shown
                DrawNow, Show,
            ]
        );
        // nothing the frame before to draw from (the panel just opened), or shapes that
        // cannot be drawn into a picture: painted live
        assert_eq!(plan(false, false, None), Live);
        assert_eq!(plan(true, false, Some(Shows::Last)), Live);
    }

    #[test]
    fn the_picture_covers_the_shapes_inside_their_clips_on_whole_pixels() {
        let window = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(1280.0, 800.0));
        let clip = egui::Rect::from_min_max(egui::pos2(900.5, 70.0), egui::pos2(1280.0, 720.0));
        let rect = |x0: f32, y0: f32, x1: f32, y1: f32| {
            egui::Shape::rect_filled(
                egui::Rect::from_min_max(egui::pos2(x0, y0), egui::pos2(x1, y1)),
                0.0,
                hydropos_palette::ui::ERROR,
            )
        };
        // one shape runs past its clip's left edge, one past the window's bottom
        let shapes = vec![
            clipped(clip, rect(850.0, 100.2, 1000.0, 200.0)),
            clipped(egui::Rect::EVERYTHING, rect(1100.0, 650.0, 1200.7, 900.0)),
        ];
        // at 1.5 pixels a point: x from floor(900.5 · 1.5) to ceil(1200.7 · 1.5), y to the
        // window's 800 · 1.5
        assert_eq!(
            pixel_rect(&key(shapes.clone(), 1.5), window),
            Some([1350, 150, 1802 - 1350, 1200 - 150])
        );
        assert_eq!(
            pixel_rect(&key(shapes, 1.0), window),
            Some([900, 100, 1201 - 900, 800 - 100])
        );
        // nothing drawn: no picture
        let outside = vec![clipped(clip, rect(10.0, 10.0, 20.0, 20.0))];
        assert_eq!(pixel_rect(&key(outside, 1.0), window), None);
    }
}
