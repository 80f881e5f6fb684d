//! [`PliantApp`]: the control window. It owns the settings (data) apart from the runtime
//! handles, draws the top bar, the panels, the 3-D preview and the status line, declares
//! the stream window, and runs every [`UiCommand`] at the end of the frame.

use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::{Arc, PoisonError};
use std::time::{Duration, Instant};

use anyhow::Context as _;
use pliant_avatar::HumanoidBone;

use super::command::{FilePurpose, UiCommand};
use super::jobs::{JobResult, Jobs};
use super::panels::controller_selector;
use super::panels::{
    AvatarPanel, GiftsPanel, InputPanel, OutputPanel, PanelCx, PhysicsPanel, ScenesPanel,
    StatsPanel,
};
use super::stream_window::StreamWindow;
use super::view3d::{self, SceneView, ViewResources};
use super::{GuiOptions, hotkeys};
use crate::api::ThrowOrder;
use crate::runtime::{Command, Notice, Runtime, RuntimeOptions, Snapshot, load_avatar};
use crate::settings::{AvatarSettings, BackgroundSetting, Settings, SourceSetting};

/// How long a message stays in the status line.
const MESSAGE_S: f32 = 8.0;
/// Settings are written at most this often.
const SAVE_EVERY: Duration = Duration::from_secs(1);

/// The panel tabs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Tab {
    Avatar,
    Input,
    Physics,
    Scenes,
    Output,
    Gifts,
    Stats,
}

impl Tab {
    const ALL: [Tab; 7] = [
        Tab::Avatar,
        Tab::Input,
        Tab::Physics,
        Tab::Scenes,
        Tab::Output,
        Tab::Gifts,
        Tab::Stats,
    ];

    fn label(self) -> &'static str {
        match self {
            Tab::Avatar => "Avatar",
            Tab::Input => "Input",
            Tab::Physics => "Physics",
            Tab::Scenes => "Scenes",
            Tab::Output => "Output",
            Tab::Gifts => "Gifts",
            Tab::Stats => "Stats",
        }
    }
}

/// The desktop app.
pub struct PliantApp {
    settings: Settings,
    settings_path: Option<PathBuf>,
    save_settings: bool,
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
    gifts_panel: GiftsPanel,
    stats_panel: StatsPanel,
    jobs: Jobs,
    load_errors: [Option<String>; 2],
    messages: VecDeque<(Instant, Notice)>,
    gift_ready_at: Option<Instant>,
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
        let settings_path = options
            .settings_path
            .clone()
            .or_else(Settings::default_path);
        let mut messages = VecDeque::new();
        let mut settings = match settings_path.as_deref().map(Settings::load).transpose() {
            Ok(settings) => settings.unwrap_or_default(),
            Err(e) => {
                messages.push_back((
                    Instant::now(),
                    Notice::Error(format!("{e}; using defaults")),
                ));
                Settings::default()
            }
        };
        if let Some((width, height)) = options.stream_size {
            settings.stream.width = width;
            settings.stream.height = height;
        }
        if let Some(background) = options.background.clone() {
            settings.stream.background = background;
        }
        if let Some(path) = &options.avatar {
            settings.avatar.path = Some(path.clone());
        }
        if let Some(port) = options.http_port {
            settings.api.http_port = port;
        }
        if let Some(port) = options.tits_port {
            settings.api.tits_port = port;
        }

        let builtin = load_avatar(None).map_err(anyhow::Error::msg)?;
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
            messages.push_back((Instant::now(), Notice::Error(e)));
        }
        if let Some(second) = &settings.second_avatar
            && let Err(e) = jobs.load_avatar(1, second.path.clone())
        {
            messages.push_back((Instant::now(), Notice::Error(e)));
        }
        let stream = StreamWindow::new(options.open_stream || settings.stream.open_at_start);
        Ok(PliantApp {
            settings,
            settings_path,
            save_settings: options.save_settings,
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
            gifts_panel: GiftsPanel::default(),
            stats_panel: StatsPanel,
            jobs,
            load_errors: [None, None],
            messages,
            gift_ready_at: None,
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
        let mut out = Vec::new();
        egui::Panel::top("top-bar").show(ui, |ui| {
            self.top_bar_ui(ui, snapshot.as_deref(), &mut out);
        });
        egui::Panel::bottom("status-line").show(ui, |ui| {
            self.status_ui(ui, snapshot.as_deref());
        });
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
        });
        self.stream.show(&ctx, &self.scene, self.has_gpu);
        out.extend(hotkeys::commands(&ctx, self.settings.auto_blink));
        for command in out {
            self.run_command(command);
        }
        self.save_if_due(false);
        ctx.request_repaint();
    }

    fn top_bar_ui(
        &mut self,
        ui: &mut egui::Ui,
        snapshot: Option<&Snapshot>,
        out: &mut Vec<UiCommand>,
    ) {
        ui.horizontal_wrapped(|ui| {
            ui.strong("pliant");
            ui.separator();
            let current = self.settings.avatar.controller;
            if let Some(controller) = controller_selector(ui, current) {
                self.settings.avatar.controller = controller;
                out.push(Command::SetController(0, controller).into());
                out.push(UiCommand::SaveSettings);
            }
            let mut compare = self.settings.compare;
            if ui
                .checkbox(&mut compare, "Side by side with ONEWAY")
                .changed()
            {
                self.settings.compare = compare;
                out.push(Command::SetCompare(compare).into());
                out.push(UiCommand::SaveSettings);
            }
            ui.separator();
            let k = snapshot
                .and_then(|s| s.avatars.iter().find(|a| a.slot == 0 && !a.twin))
                .map_or(self.settings.avatar.sim.k_stiff, |a| a.k_stiff);
            if ui.button("Softer").clicked() {
                out.push(Command::NudgeKStiff(0, -1.0).into());
            }
            ui.label(format!("k_stiff {k:.1}"));
            if ui.button("Stiffer").clicked() {
                out.push(Command::NudgeKStiff(0, 1.0).into());
            }
            ui.separator();
            if ui.button("Drop gift").clicked() {
                out.push(UiCommand::DropGift);
            }
            if ui.button("Clear gifts").clicked() {
                out.push(Command::ClearGifts.into());
            }
            ui.separator();
            let label = if self.stream.open {
                "Close stream window"
            } else {
                "Open stream window"
            };
            if ui.button(label).clicked() {
                out.push(UiCommand::ShowStreamWindow(!self.stream.open));
            }
        });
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
            Tab::Gifts => self.gifts_panel.ui(ui, &mut cx),
            Tab::Stats => self.stats_panel.ui(ui, &mut cx),
        }
    }

    fn status_ui(&mut self, ui: &mut egui::Ui, snapshot: Option<&Snapshot>) {
        ui.horizontal(|ui| {
            if self.jobs.loading.iter().any(|l| *l) {
                ui.spinner();
                ui.label("Loading avatar…");
                ui.separator();
            }
            if let Some(s) = snapshot {
                ui.label(format!(
                    "latency {:.1} ms · sim {:.0} Hz · {} objects · {} hits",
                    s.stats.latency_ms, s.stats.measured_rate_hz, s.stats.objects, s.stats.hits
                ));
                ui.separator();
            }
            let now = Instant::now();
            self.messages
                .retain(|(at, _)| now.duration_since(*at).as_secs_f32() < MESSAGE_S);
            match self.messages.back() {
                Some((_, Notice::Error(text))) => {
                    ui.colored_label(egui::Color32::from_rgb(230, 80, 80), text);
                }
                Some((_, Notice::Info(text))) => {
                    ui.label(text);
                }
                None => {
                    ui.weak(hotkeys::HELP);
                }
            }
        });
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
                    self.load_errors[slot] = Some(e.clone());
                    self.message(Notice::Error(e));
                }
            },
            JobResult::Picked { purpose, path } => {
                if let Some(path) = path {
                    self.picked(purpose, path);
                }
            }
            JobResult::DialogFailed(e) => self.message(Notice::Error(e)),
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
                    self.message(Notice::Error(e));
                }
            }
            UiCommand::PickFile(purpose) => {
                if let Err(e) = self.jobs.pick_file(purpose) {
                    self.message(Notice::Error(e));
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
            UiCommand::ShowStreamWindow(open) => self.stream.open = open,
            UiCommand::StreamSettingsChanged => {
                self.scene.set_stream_settings(self.settings.stream.clone());
            }
            UiCommand::RestartApi => {
                let config = Some(self.settings.api.clone());
                match self.runtime.restart_api(config) {
                    Ok(()) => self.message(Notice::Info("gift API restarted".into())),
                    Err(e) => self.message(Notice::Error(e)),
                }
            }
            UiCommand::SaveSettings => self.mark_dirty(),
        }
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
            let catalogue = catalogue.read().unwrap_or_else(PoisonError::into_inner);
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
        self.save_if_due(true);
    }
}
