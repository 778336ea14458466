//! vkshade as a library with none of the command line's crates: a scene built in code, rendered
//! into a float image in memory. `.ci/run` runs it as
//! `cargo run --no-default-features --example render_scene`.

use vkshade::scene::{MeshSource, Object, Scene};
use vkshade::shading::{Light, LightKind};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut scene = Scene::default();
    scene.image.width = 64;
    scene.image.height = 64;
    let mut light = Light::new(LightKind::Directional);
    light.direction = vkshade::glam::DVec3::new(-1.0, -1.0, -1.0);
    scene.lights.push(light);
    scene.objects.push(Object::new(
        "ball",
        MeshSource::Sphere {
            segments: 32,
            rings: 16,
            radius: 1.0,
        },
    ));
    scene.validate()?;
    let image = vkshade::render_scene(&scene)?;
    let centre = image.at(32, 32);
    let corner = image.at(0, 0);
    if !(centre[0] > 0.1 && corner[..3] == [0.0, 0.0, 0.0]) {
        return Err(format!("the sphere is not where it should be: {centre:?} {corner:?}").into());
    }
    println!(
        "rendered {}x{}: centre {:.3} {:.3} {:.3}",
        image.width, image.height, centre[0], centre[1], centre[2]
    );
    Ok(())
}
