//! The schedule of a frame: which steps it takes, in which order — the compute passes that
//! light or push vertices; the surfaces of the parts lit per pixel, then their lighting passes;
//! then each other part's draw, a culled outline's draw preceded by the passes that choose its
//! triangles. The GPU layer records the list and derives the barriers; a new
//! pass is a new kind of step here.

use crate::gpu::{Attachments, Draw, Indices, Step};

use super::frame::{PartResources, PreparedFrame};

/// The steps that render `frame`.
pub(crate) fn steps(frame: &PreparedFrame) -> Vec<Step<'_>> {
    let mut steps = Vec::new();
    // Vertices lit (or pushed) once each, before any draw.
    for part in &frame.parts {
        if let Some(prelight) = &part.prelight {
            let sets = [&frame.frame_set, &part.set];
            steps.push(Step::Dispatch(prelight.dispatch(&part.vertices, sets)));
        }
    }
    // Lit per pixel: every surface first, then each part's pixels lit once.
    for part in &frame.parts {
        if let Some(lighting) = &part.lighting {
            steps.push(Step::Draw(lighting.surface_draw(draw(frame, part))));
        }
    }
    if let Some(surfaces) = &frame.surface_set {
        for part in &frame.parts {
            if let Some(lighting) = &part.lighting {
                let sets = [&frame.frame_set, &part.set, surfaces];
                let area = frame.screen_area(part);
                steps.push(Step::Draw(lighting.lighting_draw(sets, area)));
            }
        }
    }
    // Lit forward, depth-tested against the surfaces.
    for part in frame.parts.iter().filter(|part| part.lighting.is_none()) {
        let draw = draw(frame, part);
        match (&part.cull, &frame.depth_copy, &part.prelight) {
            (Some(cull), Some(depth), Some(pushed)) => {
                let sets = [&frame.frame_set, &part.set];
                let pushed = pushed.output(&part.vertices);
                steps.extend(cull.steps(draw, depth, pushed, &part.indices, sets));
            }
            _ => steps.push(Step::Draw(draw)),
        }
    }
    steps
}

/// A part's draw of all its triangles into the frame's colours; a prelit part's vertices are
/// what its pass wrote.
fn draw<'a>(frame: &'a PreparedFrame, part: &'a PartResources) -> Draw<'a> {
    let vertices = match &part.prelight {
        Some(prelight) => prelight.output(&part.vertices),
        None => &part.vertices,
    };
    Draw {
        pipeline: &part.pipeline,
        sets: vec![&frame.frame_set, &part.set],
        into: Attachments::Colors,
        vertices: Some(vertices),
        indices: Indices::Buffer {
            buffer: &part.indices,
            count: part.index_count,
        },
        reads_surfaces: false,
        push_constants: Vec::new(),
        area: None,
    }
}
