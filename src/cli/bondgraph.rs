//! `hydropos bondgraph`: the bond graph of the paper's Fig. 5/8 with every bond's effort and
//! flow at one instant of a scenario, as SVG, PNG or JSON.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context};
use clap::Args;

use super::common::{emit, ParamArgs, Switch};
use hydropos_core::bondgraph::draw::{draw, DrawOptions};
use hydropos_core::bondgraph::{svg, BondGraph, BondValues, Layout};
use hydropos_core::model::{CylinderModel, Params};
use hydropos_core::outputs::{self, OutputPlan};
use hydropos_core::run::{Log, Runner};
use hydropos_core::scenario::Scenario;
use hydropos_core::sim::{SimConfig, Snapshot};

/// The font the picture is set in (the SVG names it; the PNG is rasterised with it).
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

#[derive(Debug, Args)]
pub struct BondgraphArgs {
    /// Scenario file (TOML), e.g. assets/scenarios/paper_damper.toml.
    #[arg(long, value_name = "FILE")]
    pub scenario: PathBuf,
    /// Simulated time [s] of the values (default: the scenario's end); after the events at T.
    #[arg(long, value_name = "T", allow_negative_numbers = true)]
    pub at: Option<f64>,
    /// Start with the damper connected or not (overrides the scenario's start).
    #[arg(long, value_name = "on|off")]
    pub damper: Option<Switch>,
    #[command(flatten)]
    pub params: ParamArgs,
    /// Write the picture to FILE.svg or FILE.png.
    #[arg(long, value_name = "FILE.svg|FILE.png")]
    pub out: Option<PathBuf>,
    /// Picture size in pixels (default 1920 wide, the height of the layout); the graph is
    /// fitted in and centred.
    #[arg(long, value_name = "WxH")]
    pub size: Option<String>,
    /// Print the elements, junctions and bonds with their values (SI) as JSON.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    Svg,
    Png,
}

fn format_of(path: &Path) -> anyhow::Result<Format> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("svg") => Ok(Format::Svg),
        Some("png") => Ok(Format::Png),
        _ => bail!(
            "--out `{}`: unknown picture format; allowed: a file name ending in .svg or .png",
            path.display()
        ),
    }
}

/// The model and its snapshot at simulated time `t` of `scenario`, after the events at `t`.
fn snapshot_at(
    params: Params,
    scenario: &Scenario,
    t: f64,
) -> anyhow::Result<(CylinderModel, Snapshot)> {
    let mut runner = Runner::for_scenario(params, scenario, SimConfig::default(), None)?;
    runner.advance_to(t, None, &mut Log::default())?;
    Ok((runner.model().clone(), runner.snapshot()))
}

pub fn run(a: BondgraphArgs) -> anyhow::Result<()> {
    if a.out.is_none() && !a.json {
        bail!("nothing to write: give --out FILE.svg|FILE.png, --json, or both");
    }
    let size = a
        .size
        .as_deref()
        .map(super::render::parse_size)
        .transpose()?;
    let format = a.out.as_deref().map(format_of).transpose()?;
    if let Some(out) = &a.out {
        // Checked against the inputs before anything is read or made.
        let mut plan = OutputPlan::new();
        plan.input("--scenario", &a.scenario);
        if let Some(p) = &a.params.params {
            plan.input("--params", p);
        }
        plan.output("--out", out, outputs::Format::SVG_OR_PNG);
        plan.check()?;
    }
    let params = a.params.load()?;
    let scenario = super::simulate::load_scenario(&a.scenario, a.damper, None)?;
    let t = a.at.unwrap_or(scenario.duration);
    if !(t.is_finite() && t >= 0.0 && t <= scenario.duration) {
        bail!(
            "--at {t} s is not allowed: a time in [0, {}] s, the run of `{}`",
            scenario.duration,
            a.scenario.display()
        );
    }
    let title = format!(
        "{}: {}",
        a.scenario
            .file_name()
            .map_or(String::new(), |n| n.to_string_lossy().into_owned()),
        scenario.name
    );
    let (model, snap) = snapshot_at(params, &scenario, t)?;
    let graph = BondGraph::new(snap.controls.damper);
    let values = graph.evaluate(&model, &snap)?;
    if a.json {
        emit(&format!("{}\n", to_json(&graph, &values)))?;
    }
    if let (Some(target), Some(format)) = (a.out.as_deref(), format) {
        let layout = Layout::new(&graph);
        let drawing = draw(
            &graph,
            &layout,
            &values,
            &DrawOptions {
                width: 1920.0,
                title,
            },
        );
        let [dw, dh] = drawing.size;
        let size = size.unwrap_or([dw.round() as u32, dh.round() as u32]);
        let text = svg::to_svg(&drawing);
        let bytes = match format {
            Format::Svg => with_size(&text, size, [dw, dh]).into_bytes(),
            Format::Png => png_bytes(&rasterise(&text, size)?)?,
        };
        // whole or not at all: a failure leaves an existing picture as it was
        outputs::write_whole("--out", target, |w| std::io::Write::write_all(w, &bytes))?;
        eprintln!(
            "wrote {} (t = {:.4} s, {}x{})",
            target.display(),
            values.t,
            size[0],
            size[1]
        );
    }
    Ok(())
}

/// The SVG with the requested size; the view box keeps the drawing's coordinates, so it is
/// fitted in and centred (SVG's default `xMidYMid meet`).
fn with_size(svg: &str, size: [u32; 2], drawn: [f32; 2]) -> String {
    let from = format!(r#"width="{:.0}" height="{:.0}""#, drawn[0], drawn[1]);
    svg.replacen(
        &from,
        &format!(r#"width="{}" height="{}""#, size[0], size[1]),
        1,
    )
}

/// Rasterises the SVG with resvg (pure Rust, no GPU or system fonts: the bundled DejaVu
/// Sans), the graph fitted in and centred on a white canvas of `size`. resvg reads the very
/// SVG the command writes, so the PNG and the SVG cannot differ.
pub fn rasterise(svg_text: &str, size: [u32; 2]) -> anyhow::Result<image::RgbaImage> {
    use resvg::tiny_skia;
    use resvg::usvg;
    let mut opt = usvg::Options::default();
    opt.fontdb_mut().load_font_data(FONT.to_vec());
    opt.fontdb_mut().set_sans_serif_family("DejaVu Sans");
    opt.font_family = "DejaVu Sans".into();
    let tree = usvg::Tree::from_str(svg_text, &opt).context("reading the bond graph's SVG")?;
    let [w, h] = size;
    let mut pixmap =
        tiny_skia::Pixmap::new(w, h).ok_or_else(|| anyhow!("cannot make a {w}x{h} picture"))?;
    let bg = hydropos_palette::bondgraph::BACKGROUND;
    pixmap.fill(tiny_skia::Color::from_rgba8(bg.0, bg.1, bg.2, 255));
    let ts = tree.size();
    let k = (w as f32 / ts.width()).min(h as f32 / ts.height());
    let tx = (w as f32 - ts.width() * k) * 0.5;
    let ty = (h as f32 - ts.height() * k) * 0.5;
    resvg::render(
        &tree,
        tiny_skia::Transform::from_row(k, 0.0, 0.0, k, tx, ty),
        &mut pixmap.as_mut(),
    );
    // Opaque everywhere (white canvas), so premultiplied RGBA is plain RGBA.
    image::RgbaImage::from_raw(w, h, pixmap.take())
        .ok_or_else(|| anyhow!("the {w}x{h} picture has the wrong number of pixels"))
}

/// The picture as an RGB PNG (it is opaque), compressed hard: a line drawing on white
/// packs well, and the file is small enough to commit or mail.
fn png_bytes(img: &image::RgbaImage) -> anyhow::Result<Vec<u8>> {
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    let rgb = image::DynamicImage::ImageRgba8(img.clone()).to_rgb8();
    let mut out = Vec::new();
    rgb.write_with_encoder(PngEncoder::new_with_quality(
        &mut out,
        CompressionType::Best,
        FilterType::Adaptive,
    ))
    .context("encoding the PNG")?;
    Ok(out)
}

/// The graph and its values as the JSON docs/bondgraph.md documents (SI, power e·f positive from
/// → to).
pub fn to_json(graph: &BondGraph, values: &BondValues) -> serde_json::Value {
    use serde_json::json;
    let elements: Vec<_> = graph
        .elements
        .iter()
        .enumerate()
        .map(|(i, e)| {
            json!({
                "id": e.id,
                "kind": values.kinds.get(i).copied().unwrap_or(e.kind).as_str(),
                "label": e.label,
                "params": e.params,
                "name": e.name,
                "equation": e.equation,
            })
        })
        .collect();
    let junctions: Vec<_> = graph
        .junctions
        .iter()
        .map(|j| {
            let ids: Vec<&str> = j
                .bonds
                .iter()
                .map(|&k| graph.bonds[k].id.as_str())
                .collect();
            json!({ "id": j.id, "kind": j.kind.as_str(), "bonds": ids, "name": j.name })
        })
        .collect();
    let bonds: Vec<_> = graph
        .bonds
        .iter()
        .zip(&values.bonds)
        .map(|(b, v)| {
            let (eu, fu) = b.domain.units();
            json!({
                "id": b.id,
                "from": b.from,
                "to": b.to,
                "effort": v.effort,
                "flow": v.flow,
                "effort_unit": eu,
                "flow_unit": fu,
                "power": v.power(),
                "causal_stroke": v.stroke.as_str(),
            })
        })
        .collect();
    json!({
        "t": values.t,
        "friction": match values.friction {
            hydropos_core::model::Friction::Stuck => "stuck",
            hydropos_core::model::Friction::SlidingPos => "sliding+",
            hydropos_core::model::Friction::SlidingNeg => "sliding-",
        },
        "elements": elements,
        "junctions": junctions,
        "bonds": bonds,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_and_sizes() {
        assert_eq!(format_of(Path::new("a/b.SVG")).unwrap(), Format::Svg);
        assert_eq!(format_of(Path::new("b.png")).unwrap(), Format::Png);
        let e = format_of(Path::new("b.pdf")).unwrap_err().to_string();
        assert!(e.contains(".svg or .png"), "{e}");
        assert!(format_of(Path::new("noext")).is_err());
        let s = r#"<svg width="1920" height="1090" viewBox="0 0 1920 1090">"#;
        assert_eq!(
            with_size(s, [800, 600], [1920.0, 1090.0]),
            r#"<svg width="800" height="600" viewBox="0 0 1920 1090">"#
        );
    }
}
