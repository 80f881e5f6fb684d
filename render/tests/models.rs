//! Models can be removed (an app replacing its avatar frees the old one's GPU memory): a
//! removed id draws nothing, and the next upload reuses its slot.

mod support;

use pliant_render::offscreen::RenderRequest;

const W: u32 = 160;
const H: u32 = 90;

fn opaque_pixels(image: &image::RgbaImage) -> usize {
    image.pixels().filter(|p| p[3] > 0).count()
}

#[test]
fn a_removed_model_draws_nothing_and_its_slot_is_reused() {
    let Some(mut r) = support::offscreen("a_removed_model_draws_nothing", W, H) else {
        return;
    };
    let avatar = support::default_avatar();
    let request = RenderRequest {
        width: W,
        height: H,
        ..RenderRequest::default()
    };
    let first = r.add_model(&avatar);
    let second = r.add_model(&avatar);
    assert_eq!(r.renderer.model_count(), 2);
    let frame = r.frame_for(first, &avatar, &request);
    let drawn = opaque_pixels(&r.render(&frame).expect("render"));
    assert!(drawn > 500, "the avatar covers {drawn} pixels");

    assert!(r.renderer.remove_model(first));
    assert!(!r.renderer.remove_model(first), "already removed");
    assert_eq!(r.renderer.model_count(), 1);
    // A frame that still names the removed model renders, without it.
    let stale = r.render(&frame).expect("render with a stale id");
    assert_eq!(opaque_pixels(&stale), 0);

    let third = r.add_model(&avatar);
    assert_eq!(third, first, "the freed slot is reused");
    assert_ne!(third, second);
    let again = r
        .render(&r.frame_for(third, &avatar, &request))
        .expect("render");
    assert_eq!(opaque_pixels(&again), drawn, "the same avatar again");
}
