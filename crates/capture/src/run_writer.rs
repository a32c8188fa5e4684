//! Encoding of a run (layout, ticks, events) into the topics of `LOG_FORMAT.md`.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use foxglove::messages as fx;
use serde::Serialize;
use serde::ser::{SerializeMap, SerializeSeq, Serializer};

use crate::error::{CaptureError, Result};
use crate::log_writer::{ChannelId, LogOptions, LogWriter, time_ns};
use crate::scene;
use crate::schemas;
use crate::types::{
    ContactRecord, Event, EventKind, JointLimits, LevelRecord, RecorderOptions, RunLayout,
    SimContactRecord, TaskRecord, TickFrame, Timings,
};

/// Topic names.
pub mod topics {
    /// Static description of the run (JSON `osid.Model`), once.
    pub const MODEL: &str = "/model";
    /// Actuated joints (JSON `osid.JointState`), every tick.
    pub const JOINT_STATES: &str = "/joint_states";
    /// Floating-base state, CoM, CP, ZMP (JSON `osid.State`), every tick.
    pub const STATE: &str = "/state";
    /// Link poses (`foxglove.FrameTransforms`), every `viz_interval` (100 Hz by default).
    pub const TF: &str = "/tf";
    /// Robot geometry (`foxglove.SceneUpdate`), first tick and every scene interval.
    pub const SCENE_ROBOT: &str = "/scene/robot";
    /// Scene objects (`foxglove.SceneUpdate`), first tick and every scene interval.
    pub const SCENE_ENVIRONMENT: &str = "/scene/environment";
    /// Contacts, forces, CoM/CP/ZMP, support polygon (`foxglove.SceneUpdate`), every
    /// `viz_interval` (100 Hz by default).
    pub const SCENE_MARKERS: &str = "/scene/markers";
    /// Solver and hierarchy (JSON `osid.Controller`), every tick.
    pub const CONTROLLER: &str = "/controller";
    /// Contact forces (JSON `osid.Contacts`), every tick.
    pub const CONTACTS: &str = "/contacts";
    /// The walking pattern generator's plan (JSON `osid.Walking`), every tick of a walking run.
    pub const WALKING: &str = "/walking";
    /// Events (JSON `osid.Event`).
    pub const EVENTS: &str = "/events";
    /// Events for Foxglove's Log panel (`foxglove.Log`).
    pub const LOG: &str = "/log";
    /// The topics written at every tick ([`RecorderOptions::exact`](crate::RecorderOptions::exact);
    /// by default `/tf` and `/scene/markers` are written every `viz_interval`).
    pub const EVERY_TICK: [&str; 6] =
        [JOINT_STATES, STATE, TF, SCENE_MARKERS, CONTROLLER, CONTACTS];
}

/// What a finished run log holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RecordStats {
    /// Ticks written.
    pub ticks: u64,
    /// Ticks dropped because the queue was full (non-blocking mode).
    pub dropped: u64,
    /// MCAP messages written (all topics).
    pub messages: u64,
    /// Bytes written (the file size).
    pub bytes: u64,
}

struct Channels {
    model: ChannelId,
    joint_states: ChannelId,
    state: ChannelId,
    tf: ChannelId,
    robot: ChannelId,
    environment: ChannelId,
    markers: ChannelId,
    controller: ChannelId,
    contacts: ChannelId,
    walking: ChannelId,
    events: ChannelId,
    log: ChannelId,
}

impl Channels {
    /// Registers every topic of a run, in the order readers list them.
    fn add<W: Write>(log: &mut LogWriter<W>) -> Result<Self> {
        Ok(Channels {
            model: log.add_json_channel(topics::MODEL, "osid.Model", schemas::MODEL)?,
            joint_states: log.add_json_channel(
                topics::JOINT_STATES,
                "osid.JointState",
                schemas::JOINT_STATE,
            )?,
            state: log.add_json_channel(topics::STATE, "osid.State", schemas::STATE)?,
            tf: log.add_encoded_channel::<fx::FrameTransforms>(topics::TF)?,
            robot: log.add_encoded_channel::<fx::SceneUpdate>(topics::SCENE_ROBOT)?,
            environment: log.add_encoded_channel::<fx::SceneUpdate>(topics::SCENE_ENVIRONMENT)?,
            markers: log.add_encoded_channel::<fx::SceneUpdate>(topics::SCENE_MARKERS)?,
            controller: log.add_json_channel(
                topics::CONTROLLER,
                "osid.Controller",
                schemas::CONTROLLER,
            )?,
            contacts: log.add_json_channel(topics::CONTACTS, "osid.Contacts", schemas::CONTACTS)?,
            walking: log.add_json_channel(topics::WALKING, "osid.Walking", schemas::WALKING)?,
            events: log.add_json_channel(topics::EVENTS, "osid.Event", schemas::EVENT)?,
            log: log.add_encoded_channel::<fx::Log>(topics::LOG)?,
        })
    }
}

/// The `/scene/markers` message, one world-frame entity refilled every visual tick.
fn markers_update() -> fx::SceneUpdate {
    fx::SceneUpdate {
        deletions: Vec::new(),
        entities: vec![fx::SceneEntity {
            frame_id: "world".into(),
            id: "markers".into(),
            ..Default::default()
        }],
    }
}

/// The line loop every support polygon is drawn with.
fn polygon_line() -> fx::LinePrimitive {
    fx::LinePrimitive {
        r#type: fx::line_primitive::Type::LineLoop as i32,
        pose: Some(scene::pose(&crate::Pose::IDENTITY)),
        thickness: 0.005,
        scale_invariant: false,
        color: Some(scene::color(POLYGON_COLOR)),
        ..Default::default()
    }
}

// Marker colours (RGBA).
const CONTACT_COLOR: [f32; 4] = [1.0, 0.55, 0.0, 1.0];
const SIM_CONTACT_COLOR: [f32; 4] = [0.85, 0.2, 0.85, 0.8];
const COM_COLOR: [f32; 4] = [0.0, 0.8, 0.0, 1.0];
const CP_COLOR: [f32; 4] = [0.9, 0.0, 0.0, 1.0];
const ZMP_COLOR: [f32; 4] = [0.0, 0.3, 1.0, 1.0];
const POLYGON_COLOR: [f32; 4] = [0.0, 0.75, 0.85, 1.0];
const FOOTSTEP_COLOR: [f32; 4] = [1.0, 0.85, 0.0, 1.0];

/// The synchronous encoder of a run: what the [`Recorder`](crate::Recorder)'s writer thread
/// runs, usable directly by offline tools that do not want a thread.
///
/// `/model` is written with the first tick or event (at its time; at t = 0 by
/// [`RunWriter::finish`] if there was none), `/scene/robot` and `/scene/environment` at the first
/// tick and then every `scene_interval`.
pub struct RunWriter<W: Write = BufWriter<File>> {
    log: LogWriter<W>,
    layout: RunLayout,
    ch: Channels,
    tf_msg: fx::FrameTransforms,
    markers: fx::SceneUpdate,
    spare_line: fx::LinePrimitive,
    robot_scene: fx::SceneUpdate,
    environment_scene: fx::SceneUpdate,
    log_msg: fx::Log,
    scene_interval_ns: u64,
    next_scene_ns: Option<u64>,
    viz_interval_ns: u64,
    next_viz_ns: Option<u64>,
    model_written: bool,
    ticks: u64,
    /// Point-cloud channels by topic, added at their first message.
    clouds: Vec<(String, ChannelId)>,
}

impl RunWriter<BufWriter<File>> {
    /// Creates the log file (see [`RecorderOptions::overwrite`]).
    pub fn create(
        path: impl AsRef<Path>,
        layout: RunLayout,
        options: &RecorderOptions,
    ) -> Result<Self> {
        validate(options)?;
        let log = LogWriter::create(path, &log_options(options))?;
        Self::new(log, layout, options)
    }
}

pub(crate) fn log_options(o: &RecorderOptions) -> LogOptions {
    LogOptions {
        overwrite: o.overwrite,
        compression: o.compression,
        flush_interval: o.flush_interval,
        json_digits: o.plot_digits,
        ..LogOptions::default()
    }
}

pub(crate) fn validate(o: &RecorderOptions) -> Result<()> {
    if !(o.flush_interval > 0.0 && o.flush_interval <= 1.0) {
        return Err(CaptureError::InvalidOptions(format!(
            "flush_interval must be in (0, 1] s, got {}",
            o.flush_interval
        )));
    }
    if !(o.scene_interval > 0.0 && o.scene_interval.is_finite()) {
        return Err(CaptureError::InvalidOptions(format!(
            "scene_interval must be finite and > 0, got {}",
            o.scene_interval
        )));
    }
    if !(o.viz_interval >= 0.0 && o.viz_interval.is_finite()) {
        return Err(CaptureError::InvalidOptions(format!(
            "viz_interval must be finite and ≥ 0, got {}",
            o.viz_interval
        )));
    }
    crate::log_writer::validate_digits(o.plot_digits)?;
    if o.queue_capacity == 0 {
        return Err(CaptureError::InvalidOptions(
            "queue_capacity must be ≥ 1".into(),
        ));
    }
    Ok(())
}

impl<W: Write> RunWriter<W> {
    /// Writes the run log to any byte stream (see [`LogWriter::from_writer`]).
    pub fn from_writer(writer: W, layout: RunLayout, options: &RecorderOptions) -> Result<Self> {
        validate(options)?;
        let log = LogWriter::from_writer(writer, &log_options(options))?;
        Self::new(log, layout, options)
    }

    fn new(mut log: LogWriter<W>, layout: RunLayout, options: &RecorderOptions) -> Result<Self> {
        let ch = Channels::add(&mut log)?;
        let tf_msg = fx::FrameTransforms {
            transforms: layout.links.iter().map(|l| transform_for(l)).collect(),
        };
        let geometry = layout.robot_geometry.iter().chain(&layout.environment);
        let mut meshes = scene::MeshFiles::new(geometry, options.embed_meshes_up_to);
        Ok(RunWriter {
            robot_scene: scene::robot_scene(&layout.robot_geometry, &mut meshes),
            environment_scene: scene::environment_scene(&layout.environment, &mut meshes),
            log,
            layout,
            ch,
            tf_msg,
            markers: markers_update(),
            spare_line: polygon_line(),
            log_msg: fx::Log {
                name: "osid".into(),
                ..Default::default()
            },
            scene_interval_ns: ((options.scene_interval * 1e9).round() as u64).max(1),
            next_scene_ns: None,
            viz_interval_ns: (options.viz_interval * 1e9).round() as u64,
            next_viz_ns: None,
            model_written: false,
            ticks: 0,
            clouds: Vec::new(),
        })
    }

    /// The run layout.
    pub fn layout(&self) -> &RunLayout {
        &self.layout
    }

    /// The MCAP layer (e.g. to add channels of your own before the first tick).
    pub fn log_writer(&mut self) -> &mut LogWriter<W> {
        &mut self.log
    }

    /// Ticks written.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// See [`LogWriter::flushed_until`].
    pub fn flushed_until(&self) -> Option<f64> {
        self.log.flushed_until()
    }

    /// See [`LogWriter::written_until`].
    pub fn written_until(&self) -> Option<f64> {
        self.log.written_until()
    }

    fn model_json(&self) -> serde_json::Value {
        let l = &self.layout;
        let mut m = serde_json::json!({
            "robot": l.robot,
            "scene": l.scene,
            "nq": l.nq,
            "nv": l.nv,
            "mass": l.mass,
            "dt": l.dt,
            "force_scale": l.force_scale,
            "joints": l.joints,
            "links": l.links,
            "contact_frames": l.contact_frames,
        });
        if let Some(obj) = m.as_object_mut() {
            match &l.extra {
                serde_json::Value::Null => {}
                serde_json::Value::Object(extra) => {
                    for (k, v) in extra {
                        obj.entry(k.clone()).or_insert_with(|| v.clone());
                    }
                }
                other => {
                    obj.entry("extra").or_insert_with(|| other.clone());
                }
            }
        }
        m
    }

    fn ensure_model(&mut self, t: f64) -> Result<()> {
        if !self.model_written {
            let m = self.model_json();
            self.log.write_json(self.ch.model, t, &m)?;
            self.model_written = true;
        }
        Ok(())
    }

    /// Encodes and writes one tick: the plot topics, and the scenes and 3D topics when due.
    pub fn write_tick(&mut self, f: &TickFrame) -> Result<()> {
        let ns = time_ns(f.t)?;
        self.ensure_model(f.t)?;
        let stamp = scene::timestamp(ns);
        self.write_scenes_if_due(f.t, ns, stamp)?;
        self.write_joint_states(f, stamp)?;
        self.write_state(f)?;
        self.write_viz_if_due(f, ns, stamp)?;
        self.write_controller(f)?;
        self.write_contacts(f)?;
        self.write_walking(f)?;
        self.ticks += 1;
        Ok(())
    }

    /// `/joint_states`.
    fn write_joint_states(&mut self, f: &TickFrame, stamp: fx::Timestamp) -> Result<()> {
        let js = JointStateMsg {
            timestamp: Stamp {
                sec: stamp.sec(),
                nsec: stamp.nsec(),
            },
            name: Names(&self.layout.joints),
            position: &f.joint_position,
            velocity: &f.joint_velocity,
            effort: &f.joint_effort,
        };
        self.log.write_json(self.ch.joint_states, f.t, &js)
    }

    /// `/state`.
    fn write_state(&mut self, f: &TickFrame) -> Result<()> {
        let st = StateMsg {
            t: f.t,
            q: &f.q,
            v: &f.v,
            base_height: f.base_height,
            com: f.com,
            com_vel: f.com_vel,
            cp: f.cp,
            zmp: f.zmp,
            support_polygon: &f.support_polygon,
        };
        self.log.write_json(self.ch.state, f.t, &st)
    }

    /// `/controller`.
    fn write_controller(&mut self, f: &TickFrame) -> Result<()> {
        let c = ControllerMsg {
            t: f.t,
            status: &f.status,
            iterations: f.iterations,
            n_variables: f.n_variables,
            timings: &f.timings,
            tasks: TaskMap(&f.tasks),
            levels: &f.levels,
            active_inequalities: f.active_inequalities,
            contact_slack: f.contact_slack,
        };
        self.log.write_json(self.ch.controller, f.t, &c)
    }

    /// `/contacts`: the controller's and the plant's.
    fn write_contacts(&mut self, f: &TickFrame) -> Result<()> {
        let c = ContactsMsg {
            t: f.t,
            controller: ContactMap(&f.contacts),
            sim: SimMap(&f.sim_contacts),
        };
        self.log.write_json(self.ch.contacts, f.t, &c)
    }

    /// `/walking`, on the ticks a walker runs.
    fn write_walking(&mut self, f: &TickFrame) -> Result<()> {
        if !f.walking.active {
            return Ok(());
        }
        let w = &f.walking;
        let m = WalkingMsg {
            t: f.t,
            phase: &w.phase,
            com_ref: w.com_ref,
            zmp_ref: w.zmp_ref,
            footsteps: &w.footsteps,
            zmp_preview: &w.zmp_preview,
            swing_ref: w.swing_ref,
            swing: w.swing,
            foot_size: w.foot_size,
        };
        self.log.write_json(self.ch.walking, f.t, &m)
    }

    /// `/scene/robot` and `/scene/environment` at the first tick and every `scene_interval`.
    fn write_scenes_if_due(&mut self, t: f64, ns: u64, stamp: fx::Timestamp) -> Result<()> {
        if self.next_scene_ns.is_some_and(|next| ns < next) {
            return Ok(());
        }
        let scenes = self
            .robot_scene
            .entities
            .iter_mut()
            .chain(self.environment_scene.entities.iter_mut());
        for e in scenes {
            e.timestamp = Some(stamp);
        }
        self.log
            .write_encoded(self.ch.robot, t, &self.robot_scene)?;
        self.log
            .write_encoded(self.ch.environment, t, &self.environment_scene)?;
        self.next_scene_ns = Some(ns.saturating_add(self.scene_interval_ns));
        Ok(())
    }

    /// `/tf` and `/scene/markers` at the first tick and every `viz_interval`.
    fn write_viz_if_due(&mut self, f: &TickFrame, ns: u64, stamp: fx::Timestamp) -> Result<()> {
        if self.next_viz_ns.is_some_and(|next| ns < next) {
            return Ok(());
        }
        self.fill_tf(f, stamp);
        self.log.write_encoded(self.ch.tf, f.t, &self.tf_msg)?;
        self.fill_markers(f, stamp);
        self.log
            .write_encoded(self.ch.markers, f.t, &self.markers)?;
        self.next_viz_ns = Some(next_due(ns, self.viz_interval_ns));
        Ok(())
    }

    fn fill_tf(&mut self, f: &TickFrame, stamp: fx::Timestamp) {
        let n = self.layout.links.len().min(f.link_poses.len());
        let tfs = &mut self.tf_msg.transforms;
        if tfs.len() > n {
            tfs.truncate(n);
        }
        while tfs.len() < n {
            tfs.push(transform_for(&self.layout.links[tfs.len()]));
        }
        let d = self.log.json_digits();
        for (tr, p) in tfs.iter_mut().zip(&f.link_poses) {
            tr.timestamp = Some(stamp);
            tr.translation = Some(scene::vec3(rounded(p.translation, d)));
            tr.rotation = Some(scene::quat(rounded(p.rotation, d)));
        }
    }

    fn fill_markers(&mut self, f: &TickFrame, stamp: fx::Timestamp) {
        let scale = self.layout.force_scale;
        let Some(e) = self.markers.entities.first_mut() else {
            return;
        };
        let d = self.log.json_digits();
        e.timestamp = Some(stamp);
        e.spheres.clear();
        e.arrows.clear();
        push_contacts(e, f, d, scale);
        push_balance_points(e, f, d);
        if f.support_polygon.len() >= 2 {
            if e.lines.is_empty() {
                e.lines.push(std::mem::take(&mut self.spare_line));
            }
            if let Some(line) = e.lines.first_mut() {
                line.points.clear();
                line.points.extend(
                    f.support_polygon
                        .iter()
                        .map(|&p| scene::point3(rounded(p, d))),
                );
            }
        } else if let Some(line) = e.lines.pop() {
            self.spare_line = line;
        }
        self.fill_walking_markers(f, stamp);
    }

    /// The planned footprints (line loops) and the ZMP preview (small spheres), on a second
    /// entity of `/scene/markers` that exists once the run walks.
    fn fill_walking_markers(&mut self, f: &TickFrame, stamp: fx::Timestamp) {
        let w = &f.walking;
        if !w.active {
            return;
        }
        if self.markers.entities.len() < 2 {
            self.markers.entities.push(fx::SceneEntity {
                frame_id: "world".into(),
                id: "walking".into(),
                ..Default::default()
            });
        }
        let template = self.spare_line.clone();
        let e = &mut self.markers.entities[1];
        e.timestamp = Some(stamp);
        e.spheres.clear();
        e.spheres.extend(
            w.zmp_preview
                .iter()
                .map(|z| scene::sphere([z[0], z[1], 0.0], 0.015, ZMP_COLOR)),
        );
        e.lines.truncate(w.footprints.len());
        while e.lines.len() < w.footprints.len() {
            let mut l = template.clone();
            l.color = Some(scene::color(FOOTSTEP_COLOR));
            e.lines.push(l);
        }
        for (l, corners) in e.lines.iter_mut().zip(&w.footprints) {
            l.points.clear();
            l.points.extend(corners.iter().map(|&p| scene::point3(p)));
        }
    }

    /// Writes an event on `/events` (JSON) and `/log` (`foxglove.Log`).
    pub fn write_event(&mut self, ev: &Event) -> Result<()> {
        let ns = time_ns(ev.t)?;
        self.ensure_model(ev.t)?;
        self.log.write_json(self.ch.events, ev.t, ev)?;
        let m = &mut self.log_msg;
        m.timestamp = Some(scene::timestamp(ns));
        m.level = match ev.kind {
            EventKind::Warning | EventKind::Limit => fx::log::Level::Warning,
            EventKind::Error => fx::log::Level::Error,
            _ => fx::log::Level::Info,
        } as i32;
        m.message.clear();
        m.message.push_str(ev.kind.as_str());
        if !ev.name.is_empty() {
            m.message.push(' ');
            m.message.push_str(&ev.name);
        }
        if !ev.detail.is_empty() {
            m.message.push_str(": ");
            m.message.push_str(&ev.detail);
        }
        self.log.write_encoded(self.ch.log, ev.t, &self.log_msg)
    }

    /// Writes a `foxglove.PointCloud` on `topic` at sim time `t` (the channel is added with its
    /// first message: a run that logs none has no such channel), e.g. a reconstructed surface.
    pub fn write_point_cloud(&mut self, topic: &str, t: f64, cloud: &fx::PointCloud) -> Result<()> {
        time_ns(t)?;
        self.ensure_model(t)?;
        let ch = match self.clouds.iter().find(|(n, _)| n == topic) {
            Some((_, c)) => *c,
            None => {
                let c = self.log.add_encoded_channel::<fx::PointCloud>(topic)?;
                self.clouds.push((topic.to_string(), c));
                c
            }
        };
        self.log.write_encoded(ch, t, cloud)
    }

    /// Writes `/model` if nothing was written yet, closes the log (summary, footer) and flushes.
    pub fn finish(self) -> Result<RecordStats> {
        self.finish_into_inner().map(|(s, _)| s)
    }

    /// Like [`RunWriter::finish`], and returns the byte stream.
    pub fn finish_into_inner(mut self) -> Result<(RecordStats, W)> {
        self.ensure_model(0.0)?;
        let ticks = self.ticks;
        let (s, w) = self.log.finish_into_inner()?;
        Ok((
            RecordStats {
                ticks,
                dropped: 0,
                messages: s.messages,
                bytes: s.bytes,
            },
            w,
        ))
    }
}

/// The controller's contact points with their forces (per point, or the resultant at the
/// points' mean), then the plant's sensed contacts.
fn push_contacts(e: &mut fx::SceneEntity, f: &TickFrame, d: Option<u8>, scale: f64) {
    for c in &f.contacts {
        for &p in &c.points {
            e.spheres
                .push(scene::sphere(rounded(p, d), 0.03, CONTACT_COLOR));
        }
        if !c.forces.is_empty() && c.forces.len() == c.points.len() {
            for (&p, &fp) in c.points.iter().zip(&c.forces) {
                e.arrows.extend(scene::arrow(
                    rounded(p, d),
                    rounded(fp, d),
                    scale,
                    CONTACT_COLOR,
                ));
            }
        } else if !c.points.is_empty() {
            let k = c.points.len() as f64;
            let mut m = [0.0; 3];
            for p in &c.points {
                for i in 0..3 {
                    m[i] += p[i] / k;
                }
            }
            e.arrows.extend(scene::arrow(
                rounded(m, d),
                rounded(c.force, d),
                scale,
                CONTACT_COLOR,
            ));
        }
    }
    for s in &f.sim_contacts {
        e.spheres
            .push(scene::sphere(rounded(s.point, d), 0.02, SIM_CONTACT_COLOR));
        e.arrows.extend(scene::arrow(
            rounded(s.point, d),
            rounded(s.force, d),
            scale,
            SIM_CONTACT_COLOR,
        ));
    }
}

/// The CoM, the capture point and the ZMP.
fn push_balance_points(e: &mut fx::SceneEntity, f: &TickFrame, d: Option<u8>) {
    e.spheres
        .push(scene::sphere(rounded(f.com, d), 0.05, COM_COLOR));
    e.spheres
        .push(scene::sphere(rounded(f.cp, d), 0.04, CP_COLOR));
    if let Some(z) = f.zmp {
        e.spheres
            .push(scene::sphere(rounded(z, d), 0.04, ZMP_COLOR));
    }
}

/// `v` with `digits` significant digits per component (as it is without `digits`).
fn rounded<const N: usize>(v: [f64; N], digits: Option<u8>) -> [f64; N] {
    match digits {
        Some(d) => v.map(|x| crate::digits::round_significant(x, d)),
        None => v,
    }
}

/// The first time on the `interval` grid after `ns` (every tick when `interval` is 0). On the
/// grid, not `ns + interval`, so a tick period that does not divide the interval does not slow
/// the rate down.
fn next_due(ns: u64, interval: u64) -> u64 {
    if interval == 0 {
        return ns;
    }
    (ns / interval + 1)
        .saturating_mul(interval)
        .saturating_sub(interval / 100)
}

fn transform_for(link: &str) -> fx::FrameTransform {
    fx::FrameTransform {
        timestamp: None,
        parent_frame_id: "world".into(),
        child_frame_id: link.into(),
        translation: Some(scene::vec3([0.0; 3])),
        rotation: Some(scene::quat([0.0, 0.0, 0.0, 1.0])),
    }
}

// ----------------------------------------------------------------------------- JSON messages

#[derive(Serialize)]
struct Stamp {
    sec: u32,
    nsec: u32,
}

struct Names<'a>(&'a [JointLimits]);

impl Serialize for Names<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(self.0.len()))?;
        for j in self.0 {
            seq.serialize_element(&j.name)?;
        }
        seq.end()
    }
}

#[derive(Serialize)]
struct JointStateMsg<'a> {
    timestamp: Stamp,
    name: Names<'a>,
    position: &'a [f64],
    velocity: &'a [f64],
    effort: &'a [f64],
}

#[derive(Serialize)]
struct WalkingMsg<'a> {
    t: f64,
    phase: &'a str,
    com_ref: [f64; 2],
    zmp_ref: [f64; 2],
    footsteps: &'a [[f64; 4]],
    zmp_preview: &'a [[f64; 2]],
    swing_ref: Option<[f64; 3]>,
    swing: Option<[f64; 3]>,
    foot_size: [f64; 2],
}

#[derive(Serialize)]
struct StateMsg<'a> {
    t: f64,
    q: &'a [f64],
    v: &'a [f64],
    base_height: f64,
    com: [f64; 3],
    com_vel: [f64; 3],
    cp: [f64; 3],
    zmp: Option<[f64; 3]>,
    support_polygon: &'a [[f64; 3]],
}

#[derive(Serialize)]
struct ControllerMsg<'a> {
    t: f64,
    status: &'a str,
    iterations: usize,
    n_variables: usize,
    timings: &'a Timings,
    tasks: TaskMap<'a>,
    levels: &'a [LevelRecord],
    active_inequalities: usize,
    contact_slack: f64,
}

struct TaskMap<'a>(&'a [TaskRecord]);

#[derive(Serialize)]
struct TaskEntry<'a> {
    priority: i32,
    error: &'a [f64],
    error_norm: f64,
    slack_norm: f64,
    active_rows: usize,
}

impl Serialize for TaskMap<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for task in self.0 {
            let entry = TaskEntry {
                priority: task.priority,
                error: &task.error,
                error_norm: task.error.iter().map(|e| e * e).sum::<f64>().sqrt(),
                slack_norm: task.slack_norm,
                active_rows: task.active_rows,
            };
            m.serialize_entry(&task.name, &entry)?;
        }
        m.end()
    }
}

#[derive(Serialize)]
struct ContactsMsg<'a> {
    t: f64,
    controller: ContactMap<'a>,
    sim: SimMap<'a>,
}

struct ContactMap<'a>(&'a [ContactRecord]);

#[derive(Serialize)]
struct ContactEntry<'a> {
    force: [f64; 3],
    moment: [f64; 3],
    normal_forces: &'a [f64],
    fz: f64,
    cap: Option<f64>,
    points: &'a [[f64; 3]],
    forces: &'a [[f64; 3]],
}

impl Serialize for ContactMap<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for c in self.0 {
            let entry = ContactEntry {
                force: c.force,
                moment: c.moment,
                normal_forces: &c.normal_forces,
                fz: c.force[2],
                cap: c.cap,
                points: &c.points,
                forces: &c.forces,
            };
            m.serialize_entry(&c.name, &entry)?;
        }
        m.end()
    }
}

/// Simulator contacts aggregated by body, bodies in order of first appearance.
struct SimMap<'a>(&'a [SimContactRecord]);

struct BodyPoints<'a> {
    all: &'a [SimContactRecord],
    body: &'a str,
}

impl Serialize for BodyPoints<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(None)?;
        for c in self.all.iter().filter(|c| c.body == self.body) {
            seq.serialize_element(&c.point)?;
        }
        seq.end()
    }
}

#[derive(Serialize)]
struct BodyEntry<'a> {
    fz: f64,
    force: [f64; 3],
    n_points: usize,
    points: BodyPoints<'a>,
}

impl Serialize for SimMap<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(None)?;
        for (i, c) in self.0.iter().enumerate() {
            if self.0[..i].iter().any(|p| p.body == c.body) {
                continue; // body already written
            }
            let mut force = [0.0; 3];
            let mut n = 0;
            for p in self.0[i..].iter().filter(|p| p.body == c.body) {
                for (acc, x) in force.iter_mut().zip(p.force) {
                    *acc += x;
                }
                n += 1;
            }
            let entry = BodyEntry {
                fz: force[2],
                force,
                n_points: n,
                points: BodyPoints {
                    all: &self.0[i..],
                    body: &c.body,
                },
            };
            m.serialize_entry(&c.body, &entry)?;
        }
        m.end()
    }
}
