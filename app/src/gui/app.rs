//! [`PliantApp`]: the control window. It owns the settings (data) apart from the runtime
//! handles, draws the top bar, the panels, the 3-D preview and the status line, declares
//! the stream window, and runs every [`UiCommand`] at the end of the frame.

use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::Context as _;
use pliant_avatar::HumanoidBone;

use super::command::{FilePurpose, UiCommand};
use super::jobs::{JobResult, Jobs};
use super::options::GuiOptions;
use super::panels::{
    AvatarPanel, CollabPanel, GiftsPanel, InputPanel, LogPanel, OutputPanel, PanelCx, PhysicsPanel,
    ScenesPanel, StatsPanel,
};
use super::startup::StartSettings;
use super::status_line::{banner_ui, status_line_ui};
use super::stream_window::StreamWindow;
use super::tab::Tab;
use super::top_bar::top_bar_ui;
use super::view3d::{self, SceneView, ViewResources};
use super::{camera_control, hotkeys};
use crate::api::ThrowOrder;
use crate::feedback::HitFeedback;
use crate::runtime::{Command, Notice, Runtime, RuntimeOptions, Snapshot, load_avatar};
use crate::settings::{AvatarSettings, BackgroundSetting, Settings, SourceSetting};
use crate::source_watch::SourceWatch;
use crate::sync::RwLockExt as _;

/// Settings are written at most this often.
const SAVE_EVERY: Duration = Duration::from_secs(1);

/// The desktop app.
pub struct PliantApp {
    settings: Settings,
    settings_path: Option<PathBuf>,
    save_settings: bool,
    /// A problem with the settings file, shown until dismissed.
    banner: Option<String>,
    dirty_since: Option<Instant>,
    runtime: Runtime,
    scene: SceneView,
    has_gpu: bool,
    stream: StreamWindow,
    tab: Tab,
    avatar_panel: AvatarPanel,
    input_panel: InputPanel,
    physics_panel: PhysicsPanel,
    scenes_panel: ScenesPanel,
    output_panel: OutputPanel,
    collab_panel: CollabPanel,
    gifts_panel: GiftsPanel,
    stats_panel: StatsPanel,
    log_panel: LogPanel,
    jobs: Jobs,
    load_errors: [Option<String>; 2],
    messages: VecDeque<(Instant, Notice)>,
    gift_ready_at: Option<Instant>,
    feedback: HitFeedback,
    source_watch: SourceWatch,
}

impl PliantApp {
    /// Loads the settings, starts the runtime (built-in avatar at once, a saved avatar
    /// file in the background) and sets up the 3-D view on eframe's wgpu device.
    pub fn new(cc: &eframe::CreationContext<'_>, options: GuiOptions) -> anyhow::Result<Self> {
        PliantApp::with_context(&cc.egui_ctx, cc.wgpu_render_state.as_ref(), options)
    }

    /// [`PliantApp::new`] from its parts: the egui context and the wgpu render state the
    /// 3-D view draws with (`None`: no 3-D view). Tests build the app this way.
    pub fn with_context(
        ctx: &egui::Context,
        render_state: Option<&egui_wgpu::RenderState>,
        options: GuiOptions,
    ) -> anyhow::Result<Self> {
        let start = StartSettings::read(&options);
        let settings = start.settings;
        let settings_path = start.path;
        let mut messages = VecDeque::new();
        let builtin = load_avatar(None)?;
        let mut runtime_options = RuntimeOptions::from_settings(&settings, builtin);
        if !options.api {
            runtime_options.api = None;
        }
        let runtime = Runtime::start(runtime_options).context("starting the runtime")?;
        let scene = SceneView::new(
            runtime.snapshot_cell(),
            runtime.latency_probe(),
            runtime.clock(),
            settings.stream.clone(),
        );

        let has_gpu = match render_state {
            Some(state) => {
                let size = (
                    settings.stream.width.max(16),
                    settings.stream.height.max(16),
                );
                match ViewResources::new(&state.device, &state.queue, state.target_format, size) {
                    Ok(view) => {
                        state.renderer.write().callback_resources.insert(view);
                        true
                    }
                    Err(e) => {
                        messages.push_back((
                            Instant::now(),
                            Notice::Error(format!("no 3-D view: {e}")),
                        ));
                        false
                    }
                }
            }
            None => false,
        };

        let mut jobs = Jobs::default();
        jobs.set_repaint(ctx);
        if let Some(path) = settings.avatar.path.clone()
            && let Err(e) = jobs.load_avatar(0, Some(path))
        {
            messages.push_back((Instant::now(), Notice::Error(e.to_string())));
        }
        if let Some(second) = &settings.second_avatar
            && let Err(e) = jobs.load_avatar(1, second.path.clone())
        {
            messages.push_back((Instant::now(), Notice::Error(e.to_string())));
        }
        let stream = StreamWindow::new(start.open_stream);
        let feedback = HitFeedback::new(runtime.api_handles().subscribe_hits());
        crate::camera_requests::set_listening(true);
        Ok(PliantApp {
            settings,
            settings_path,
            save_settings: options.save_settings && start.may_save,
            banner: start.problem.map(|p| p.to_string()),
            dirty_since: None,
            runtime,
            scene,
            has_gpu,
            stream,
            tab: Tab::Gifts,
            avatar_panel: AvatarPanel::default(),
            input_panel: InputPanel::default(),
            physics_panel: PhysicsPanel,
            scenes_panel: ScenesPanel::default(),
            output_panel: OutputPanel::default(),
            collab_panel: CollabPanel::default(),
            gifts_panel: GiftsPanel::default(),
            stats_panel: StatsPanel,
            log_panel: LogPanel::default(),
            jobs,
            load_errors: [None, None],
            messages,
            gift_ready_at: None,
            feedback,
            source_watch: SourceWatch::default(),
        })
    }

    /// The runtime (tests read snapshots through it).
    pub fn runtime(&self) -> &Runtime {
        &self.runtime
    }

    /// The settings as edited so far.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// The settings-file banner, while shown.
    pub fn banner(&self) -> Option<&str> {
        self.banner.as_deref()
    }

    /// Whether the stream window is open.
    pub fn stream_window_open(&self) -> bool {
        self.stream.open
    }

    /// Whether the 3-D view runs on the GPU.
    pub fn has_gpu(&self) -> bool {
        self.has_gpu
    }

    /// The last avatar load error of a slot.
    pub fn load_error(&self, slot: usize) -> Option<&str> {
        self.load_errors.get(slot).and_then(|e| e.as_deref())
    }

    /// Draws the whole control window (eframe's `ui`, and tests).
    pub fn control_ui(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        self.collect_background_work(&ctx);
        let snapshot = self.runtime.snapshot();
        self.poll_feedback(snapshot.as_deref());
        if let Some(s) = &snapshot {
            self.source_watch.observe_snapshot(s);
        }
        let mut out = Vec::new();
        egui::Panel::top("top-bar").show(ui, |ui| {
            let contacts = [self.feedback.contact(0), self.feedback.contact(1)];
            top_bar_ui(
                ui,
                &mut self.settings,
                snapshot.as_deref(),
                self.stream.open,
                contacts,
                &mut out,
            );
        });
        egui::Panel::bottom("status-line").show(ui, |ui| {
            let loading = self.jobs.loading.iter().any(|l| *l);
            status_line_ui(ui, loading, snapshot.as_deref(), &mut self.messages);
        });
        if let Some(text) = &self.banner
            && banner_ui(ui, text)
        {
            self.banner = None;
        }
        egui::Panel::left("panels")
            .default_size(380.0)
            .resizable(true)
            .show(ui, |ui| {
                ui.horizontal_wrapped(|ui| {
                    for tab in Tab::ALL {
                        ui.selectable_value(&mut self.tab, tab, tab.label());
                    }
                });
                ui.separator();
                egui::ScrollArea::vertical().show(ui, |ui| {
                    self.panel_ui(ui, snapshot.as_deref(), &mut out);
                });
            });
        egui::CentralPanel::default_margins().show(ui, |ui| {
            let rect = ui.available_rect_before_wrap();
            view3d::show(ui, rect, &self.scene, self.has_gpu);
            let shot = &self.settings.stream.camera;
            if let Some(shot) = camera_control::preview_input(ui, rect, shot) {
                out.push(UiCommand::SetCamera(shot));
            }
        });
        if self.stream.show(&ctx, &self.scene, self.has_gpu) {
            // Closed with its own close button: remembered like the toolbar button.
            out.push(UiCommand::ShowStreamWindow(false));
        }
        out.extend(hotkeys::commands(&ctx, self.settings.auto_blink));
        out.extend(camera_control::slot_hotkeys(&ctx));
        if let Some(slot) = crate::camera_requests::take() {
            out.push(UiCommand::RecallCameraSlot(slot));
        }
        for command in out {
            self.run_command(command);
        }
        self.save_if_due(false);
        ctx.request_repaint();
    }

    fn panel_ui(
        &mut self,
        ui: &mut egui::Ui,
        snapshot: Option<&Snapshot>,
        out: &mut Vec<UiCommand>,
    ) {
        let catalogue = self.runtime.catalogue();
        let mut cx = PanelCx {
            settings: &mut self.settings,
            snapshot,
            out,
            api: self.runtime.api(),
            api_error: self.runtime.api_error(),
            catalogue: &catalogue,
            load_errors: &self.load_errors,
            loading: &self.jobs.loading,
        };
        match self.tab {
            Tab::Avatar => self.avatar_panel.ui(ui, &mut cx),
            Tab::Input => self.input_panel.ui(ui, &mut cx),
            Tab::Physics => self.physics_panel.ui(ui, &mut cx),
            Tab::Scenes => self.scenes_panel.ui(ui, &mut cx),
            Tab::Output => self.output_panel.ui(ui, &mut cx, self.stream.open),
            Tab::Collab => self.collab_panel.ui(ui, &mut cx),
            Tab::Gifts => self.gifts_panel.ui(ui, &mut cx),
            Tab::Stats => self.stats_panel.ui(ui, &mut cx),
            Tab::Log => {
                let log_file = self
                    .settings_path
                    .as_deref()
                    .map(crate::logging::log_path_beside);
                self.log_panel.ui(ui, log_file.as_deref());
            }
        }
    }

    fn poll_feedback(&mut self, snapshot: Option<&Snapshot>) {
        let sources = [
            Some(&self.settings.avatar.source),
            self.settings.second_avatar.as_ref().map(|a| &a.source),
        ];
        let catalogue = self.runtime.catalogue();
        for text in self
            .feedback
            .poll(&self.settings.feedback, sources, snapshot, &catalogue)
        {
            self.message(Notice::Error(text));
        }
    }

    /// The hit feedback (sounds, rumble, contact levels).
    pub fn feedback(&self) -> &HitFeedback {
        &self.feedback
    }

    fn message(&mut self, notice: Notice) {
        self.messages.push_back((Instant::now(), notice));
        while self.messages.len() > 8 {
            self.messages.pop_front();
        }
    }

    /// Drains runtime notices, finished jobs and dropped files.
    fn collect_background_work(&mut self, ctx: &egui::Context) {
        for notice in self.runtime.drain_notices() {
            self.message(notice);
        }
        // After a sim crash the runtime fell back to other avatars: stop remembering the
        // file that crashed as the one to load next time.
        if let Some(paths) = self.runtime.take_restarted_avatars() {
            self.settings.avatar.path = paths.first().cloned().flatten();
            match (paths.get(1), self.settings.second_avatar.as_mut()) {
                (Some(path), Some(second)) => second.path = path.clone(),
                (None, _) => self.settings.second_avatar = None,
                (Some(_), None) => {}
            }
            self.mark_dirty();
        }
        for result in self.jobs.drain() {
            self.job_done(result);
        }
        let dropped: Vec<PathBuf> = ctx.input(|i| {
            i.raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_path_buf())
                .filter(|p| !p.as_os_str().is_empty())
                .collect()
        });
        for path in dropped {
            self.file_dropped(path);
        }
    }

    fn file_dropped(&mut self, path: PathBuf) {
        let extension = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        match extension.as_str() {
            "bvh" => self.picked(FilePurpose::Bvh(0), path),
            "png" | "jpg" | "jpeg" => self.picked(FilePurpose::ItemPicture, path),
            "jsonl" => self.picked(FilePurpose::Recording(0), path),
            _ => self.run_command(UiCommand::LoadAvatar(0, Some(path))),
        }
    }

    fn job_done(&mut self, result: JobResult) {
        match result {
            JobResult::Avatar { slot, path, result } => match result {
                Ok(avatar) => {
                    self.load_errors[slot] = None;
                    if let Some(p) = &path {
                        self.settings.remember_recent(p);
                    }
                    if slot == 0 {
                        self.settings.avatar.path = path.clone();
                    } else {
                        let second =
                            self.settings
                                .second_avatar
                                .get_or_insert_with(|| AvatarSettings {
                                    source: SourceSetting::Scripted {
                                        motion: pliant_ik::motions::Motion::HeadTurn,
                                    },
                                    ..AvatarSettings::default()
                                });
                        second.path = path.clone();
                    }
                    self.runtime.send(Command::SetAvatar { slot, avatar, path });
                    self.mark_dirty();
                }
                Err(e) => {
                    let text = e.to_string();
                    self.load_errors[slot] = Some(text.clone());
                    self.message(Notice::Error(text));
                }
            },
            JobResult::Picked { purpose, path } => {
                if let Some(path) = path {
                    self.picked(purpose, path);
                }
            }
            JobResult::DialogFailed(e) => self.message(Notice::Error(e.to_string())),
        }
    }

    fn picked(&mut self, purpose: FilePurpose, path: PathBuf) {
        match purpose {
            FilePurpose::Avatar(slot) => self.run_command(UiCommand::LoadAvatar(slot, Some(path))),
            FilePurpose::Bvh(slot) => self.set_source(slot, SourceSetting::Bvh { path }),
            FilePurpose::Recording(slot) => {
                self.set_source(slot, SourceSetting::Recording { path });
            }
            FilePurpose::RecordTo(slot) => self.runtime.send(Command::StartRecording(slot, path)),
            FilePurpose::ItemPicture => self.gifts_panel.set_picture(path),
            FilePurpose::ItemSound => {
                let item = self.settings.gifts.item.clone();
                self.settings.feedback.item_sounds.insert(item, path);
                self.mark_dirty();
            }
            FilePurpose::Background => {
                self.settings.stream.background = BackgroundSetting::Image { path };
                self.run_command(UiCommand::StreamSettingsChanged);
                self.mark_dirty();
            }
        }
    }

    fn set_source(&mut self, slot: usize, setting: SourceSetting) {
        if slot == 0 {
            self.settings.avatar.source = setting.clone();
        } else if let Some(second) = &mut self.settings.second_avatar {
            second.source = setting.clone();
        }
        self.runtime.send(Command::SetSource(slot, setting));
        self.mark_dirty();
    }

    fn mark_dirty(&mut self) {
        self.dirty_since.get_or_insert_with(Instant::now);
    }

    fn save_if_due(&mut self, now: bool) {
        let Some(since) = self.dirty_since else {
            return;
        };
        if !self.save_settings || !(now || since.elapsed() >= SAVE_EVERY) {
            return;
        }
        self.dirty_since = None;
        if let Some(path) = &self.settings_path
            && let Err(e) = self.settings.save(path)
        {
            let text = e.to_string();
            self.message(Notice::Error(text));
        }
    }

    /// Runs one request: runtime commands go to the sim thread, the rest happens here.
    pub fn run_command(&mut self, command: UiCommand) {
        match command {
            UiCommand::Runtime(command) => self.runtime.send(command),
            UiCommand::LoadAvatar(slot, path) => {
                if let Err(e) = self.jobs.load_avatar(slot, path) {
                    self.message(Notice::Error(e.to_string()));
                }
            }
            UiCommand::PickFile(purpose) => {
                if let Err(e) = self.jobs.pick_file(purpose) {
                    self.message(Notice::Error(e.to_string()));
                }
            }
            UiCommand::DropGift => self.drop_gift(),
            UiCommand::FireTrigger(name) => self.fire_trigger(&name),
            UiCommand::AddUserItem(spec) => match self.runtime.add_user_item(&spec) {
                Ok(id) => {
                    self.settings.gifts.user_items.push(spec);
                    self.message(Notice::Info(format!("added gift item {id}")));
                    self.mark_dirty();
                }
                Err(e) => self.message(Notice::Error(format!("cannot add the item: {e}"))),
            },
            UiCommand::ShowStreamWindow(open) => {
                self.stream.open = open;
                if self.settings.stream.open_at_start != open {
                    self.settings.stream.open_at_start = open;
                    self.mark_dirty();
                }
            }
            UiCommand::StreamSettingsChanged => {
                self.scene.set_stream_settings(self.settings.stream.clone());
            }
            UiCommand::RestartApi => {
                let config = Some(self.settings.api.clone());
                match self.runtime.restart_api(config) {
                    Ok(()) => self.message(Notice::Info("gift API restarted".into())),
                    Err(e) => self.message(Notice::Error(e.to_string())),
                }
            }
            UiCommand::SaveSettings => self.mark_dirty(),
            UiCommand::StartCollab { choice, token } => {
                let name = self
                    .runtime
                    .snapshot()
                    .and_then(|s| s.avatars.first().map(|a| a.name.clone()))
                    .unwrap_or_else(|| "guest".into());
                match choice.open(token, &name, self.runtime.clock()) {
                    Ok(link) => self.runtime.send(Command::StartCollab(Arc::new(link))),
                    Err(e) => self.message(Notice::Error(format!("{e:#}"))),
                }
            }
            UiCommand::SetCamera(shot) => self.set_camera(shot),
            UiCommand::RecallCameraSlot(slot) => match self.settings.stream.camera_slot(slot) {
                Some(shot) => self.set_camera(shot),
                None => self.message(Notice::Info(format!("camera slot {} is empty", slot + 1))),
            },
            UiCommand::StoreCameraSlot(slot) => {
                let shot = self.settings.stream.camera;
                if self.settings.stream.store_camera_slot(slot, shot) {
                    self.message(Notice::Info(format!("camera saved in slot {}", slot + 1)));
                    self.mark_dirty();
                }
            }
        }
    }

    fn set_camera(&mut self, shot: crate::settings::CameraShot) {
        self.settings.stream.camera = shot;
        self.scene.set_stream_settings(self.settings.stream.clone());
        self.mark_dirty();
    }

    fn drop_gift(&mut self) {
        let gifts = self.settings.gifts.clone();
        let now = Instant::now();
        if self.gift_ready_at.is_some_and(|ready| now < ready) {
            self.message(Notice::Info("the gift button is cooling down".into()));
            return;
        }
        let item = {
            let catalogue = self.runtime.catalogue();
            let catalogue = catalogue.read_unpoisoned();
            catalogue
                .find_item(&gifts.item)
                .or_else(|| catalogue.items().first())
                .map(Arc::clone)
        };
        let Some(item) = item else {
            self.message(Notice::Error("the gift catalogue is empty".into()));
            return;
        };
        let order = ThrowOrder {
            item,
            count: gifts.count.clamp(1, 50),
            interval_s: gifts.interval_s,
            delay_s: 0.0,
            target: HumanoidBone::from_vrm1_name(&gifts.target).unwrap_or(HumanoidBone::Head),
            from: gifts.from,
        };
        if gifts.cooldown_s > 0.0 {
            self.gift_ready_at = Some(now + Duration::from_secs_f32(gifts.cooldown_s));
        }
        self.runtime.send(Command::Throw(order));
    }

    fn fire_trigger(&mut self, name: &str) {
        let result = match self.runtime.api() {
            Some(api) => api
                .activate_trigger(name)
                .map(|n| format!("\"{name}\" throws {n} gifts"))
                .map_err(|e| format!("\"{name}\": {e}")),
            None => Err("the gift API is off; triggers run through it".into()),
        };
        match result {
            Ok(text) => self.message(Notice::Info(text)),
            Err(text) => self.message(Notice::Error(text)),
        }
    }
}

impl eframe::App for PliantApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.control_ui(ui);
    }

    fn on_exit(&mut self) {
        self.save_if_due(true);
    }
}

impl Drop for PliantApp {
    fn drop(&mut self) {
        crate::camera_requests::set_listening(false);
        self.save_if_due(true);
    }
}
