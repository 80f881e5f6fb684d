//! Playing a retargeted clip as a [`TrackingSource`]: at the file's frame rate (the frame
//! whose interval contains the playback time, no interpolation), looping or holding the last
//! frame, with pause, speed and scrubbing.

use pliant_avatar::{HumanoidBone, Skeleton};

use super::retarget::RetargetedClip;
use crate::frame::{Liveness, TrackingFrame, TrackingSource};

/// Plays a clip on a skeleton.
pub struct BvhPlayer {
    clip: RetargetedClip,
    skeleton: Skeleton,
    name: String,
    time: f64,
    last_now: Option<f64>,
    /// Wrap around at the end (otherwise hold the last frame).
    pub looping: bool,
    /// Playback rate (1 = real time); negative plays backwards.
    pub speed: f64,
    playing: bool,
}

impl BvhPlayer {
    /// A player at time 0, playing, looping.
    pub fn new(clip: RetargetedClip, skeleton: Skeleton, name: impl Into<String>) -> Self {
        Self {
            clip,
            skeleton,
            name: name.into(),
            time: 0.0,
            last_now: None,
            looping: true,
            speed: 1.0,
            playing: true,
        }
    }

    /// The clip.
    pub fn clip(&self) -> &RetargetedClip {
        &self.clip
    }

    /// Playback position in seconds.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Index of the frame shown at the current time.
    pub fn frame_index(&self) -> usize {
        let dt = f64::from(self.clip.frame_time);
        let last = self.clip.frames.len().saturating_sub(1);
        if dt <= 0.0 || !self.time.is_finite() {
            return 0;
        }
        ((self.time / dt).floor().max(0.0) as usize).min(last)
    }

    /// Jumps to a time (clamped to the clip, or wrapped when looping).
    pub fn seek(&mut self, seconds: f64) {
        self.time = self.wrap(seconds);
    }

    /// Jumps to a frame.
    pub fn seek_frame(&mut self, frame: usize) {
        self.time = frame.min(self.clip.frames.len().saturating_sub(1)) as f64
            * f64::from(self.clip.frame_time);
    }

    /// Pauses (time stops advancing).
    pub fn pause(&mut self) {
        self.playing = false;
    }

    /// Resumes.
    pub fn play(&mut self) {
        self.playing = true;
    }

    /// Whether time advances.
    pub fn is_playing(&self) -> bool {
        self.playing
    }

    fn wrap(&self, t: f64) -> f64 {
        let duration = self.clip.duration();
        if !t.is_finite() || duration <= 0.0 {
            return 0.0;
        }
        if self.looping {
            t.rem_euclid(duration)
        } else {
            // The last frame starts one frame time before the end.
            t.clamp(0.0, duration - f64::from(self.clip.frame_time))
        }
    }

    /// Advances by the caller's clock and returns the frame index.
    fn advance(&mut self, now: f64) {
        if let Some(last) = self.last_now
            && self.playing
        {
            self.time = self.wrap(self.time + (now - last) * self.speed);
        }
        self.last_now = Some(now);
    }

    /// The tracking frame for the current position, stamped `now`: the full body plus
    /// head and hands from forward kinematics (for 3-point consumers).
    pub fn current_frame(&self, now: f64) -> Option<TrackingFrame> {
        let pose = self.clip.frames.get(self.frame_index())?;
        let world = self.skeleton.world_transforms(pose);
        let at = |b: HumanoidBone| self.skeleton.has(b).then(|| world[b.index()]);
        Some(TrackingFrame {
            timestamp: now,
            head: at(HumanoidBone::Head),
            left_hand: at(HumanoidBone::LeftHand),
            right_hand: at(HumanoidBone::RightHand),
            body: Some(pose.clone()),
            ..TrackingFrame::default()
        })
    }
}

impl TrackingSource for BvhPlayer {
    fn describe(&self) -> String {
        format!("BVH {}", self.name)
    }

    fn frame_at(&mut self, now: f64) -> Option<TrackingFrame> {
        self.advance(now);
        self.current_frame(now)
    }

    fn liveness(&self, _now: f64) -> Liveness {
        Liveness::Live
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bvh::names::NamingScheme;
    use crate::bvh::retarget::JointMapping;
    use glam::Vec3;
    use pliant_avatar::mannequin;

    fn clip(frames: usize) -> RetargetedClip {
        let skeleton = mannequin::skeleton();
        let frames = (0..frames)
            .map(|i| {
                let mut p = skeleton.rest_pose();
                p.hips_position = Vec3::new(i as f32, 0.9, 0.0);
                p
            })
            .collect();
        RetargetedClip {
            frames,
            frame_time: 0.1,
            unit_scale: 1.0,
            height_ratio: 1.0,
            floor_shift: 0.0,
            mapping: JointMapping {
                scheme: NamingScheme::MotionBuilder,
                bones: vec![],
                unmapped: vec![],
            },
        }
    }

    fn hips_x(player: &mut BvhPlayer, now: f64) -> f32 {
        player
            .frame_at(now)
            .and_then(|f| f.body)
            .map(|b| b.hips_position.x)
            .unwrap_or(f32::NAN)
    }

    #[test]
    fn plays_at_file_rate_loops_and_holds() {
        let mut player = BvhPlayer::new(clip(5), mannequin::skeleton(), "x");
        assert_eq!(hips_x(&mut player, 100.0), 0.0, "starts at frame 0");
        assert_eq!(
            hips_x(&mut player, 100.25),
            2.0,
            "0.25 s at 10 fps = frame 2"
        );
        assert_eq!(hips_x(&mut player, 100.55), 0.0, "wrapped after 0.5 s");
        player.looping = false;
        assert_eq!(hips_x(&mut player, 107.0), 4.0, "holds the last frame");
        let f = player.frame_at(107.0).expect("frame");
        assert!(
            f.left_hand.expect("hand").translation.x > f.right_hand.expect("hand").translation.x
        );
    }

    #[test]
    fn scrubbing_pause_and_speed() {
        let mut player = BvhPlayer::new(clip(10), mannequin::skeleton(), "x");
        player.seek_frame(7);
        assert_eq!(player.frame_index(), 7);
        player.seek(0.31);
        assert_eq!(hips_x(&mut player, 0.0), 3.0);
        player.pause();
        assert_eq!(hips_x(&mut player, 5.0), 3.0, "paused");
        player.play();
        player.speed = -1.0;
        assert_eq!(hips_x(&mut player, 5.2), 1.0, "backwards 0.2 s");
        player.seek_frame(1000);
        assert_eq!(player.frame_index(), 9);
    }
}
