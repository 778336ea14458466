//! The drawn figures of `docs/images/` — the SVG diagrams, the charts, the difference images —
//! are what `vkshade gallery` draws: each is drawn again here (a difference from the committed
//! rendered pictures, which `tests/gallery.rs` checks) and must equal the committed file exactly
//! (SVG text, or PNG pixels). No device is needed.

mod common;

use common::repo_path;
use vkshade::figures::{DRAWN, Picture, draw};
use vkshade::gallery::IMAGES_DIR;
use vkshade::image::read_png;

#[test]
fn every_drawn_figure_is_what_the_gallery_draws() {
    let root = repo_path("");
    let images = repo_path(IMAGES_DIR);
    let mut failures = Vec::new();
    for drawn in DRAWN {
        let committed = images.join(drawn.image);
        let picture = draw(drawn, &root, &images)
            .unwrap_or_else(|e| panic!("{}: cannot draw it: {e}", drawn.image));
        let same = match &picture {
            Picture::Svg(text) => std::fs::read_to_string(&committed)
                .map(|c| c.replace('\r', "") == *text)
                .unwrap_or(false),
            Picture::Png(image) => read_png(&committed).is_ok_and(|c| c == *image),
        };
        if !same {
            failures.push(drawn.image);
        }
    }
    assert!(
        failures.is_empty(),
        "drawn again, these differ from the committed files (run `vkshade gallery -o {IMAGES_DIR}` if the change is intended): {failures:?}"
    );
}

/// A changed input changes the figure: the comparison above can fail.
#[test]
fn a_difference_image_follows_its_pictures() {
    let dir = tempfile::tempdir().unwrap();
    let difference = DRAWN
        .iter()
        .find(|d| matches!(d.source, vkshade::figures::Source::Difference { .. }))
        .expect("a difference figure");
    let vkshade::figures::Source::Difference { first, second, .. } = difference.source else {
        unreachable!()
    };
    let images = repo_path(IMAGES_DIR);
    std::fs::copy(images.join(first), dir.path().join(first)).unwrap();
    // The same picture twice: no difference at all, unlike the committed figure.
    std::fs::copy(images.join(first), dir.path().join(second)).unwrap();
    let Picture::Png(same) = draw(difference, &repo_path(""), dir.path()).unwrap() else {
        panic!("a difference is a PNG")
    };
    assert!(same.pixels.iter().all(|p| p[..3] == [0, 0, 0]));
    let committed = read_png(&images.join(difference.image)).unwrap();
    assert_ne!(committed, same);
}
