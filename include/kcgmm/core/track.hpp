// Tracking a sequence: each frame's EM starts from the previous frame's estimate
// (the paper's warm start), results are handed out frame by frame.
#pragma once

#include <kcgmm/core/fit.hpp>
#include <kcgmm/core/frames.hpp>
#include <kcgmm/core/joint_convention.hpp>
#include <kcgmm/core/poses.hpp>
#include <kcgmm/core/progress.hpp>
#include <kcgmm/core/quality.hpp>

#include <cstddef>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace kcgmm {

class PoseStream;

// Recovery (beyond the paper; src/track/recovery.hpp): when a frame goes bad —
// its penalised log-likelihood per point drops more than drop_per_point below
// the median of the last `window` frames, or (on_lost, off by default) the
// lost rule flags it after a frame it did not flag —, on the first fitted frame
// (check_first), every check_every frames (0: never) and every lost_every
// flagged frames (0: never), EM is rerun from the look-alikes of the last good
// pose and of the current estimate (for a body: turned 180° about the
// vertical, limbs swapped left/right, both), and from the turns below; the
// starts better than the current estimate by
// min_gain_per_point on the frame are tracked with it over the next
// `lookahead` frames (a mirror image can fit one frame better) and the best
// summed objective is kept if it is better by the margin there too; a change
// marks the frame recovered.
struct RecoveryOptions {
  // On by default since session 26 (docs/measurements.md, "The recovery on by
  // default"): from the joints every rendered clip's records are the same,
  // without --init no clip is worse, and the real footage's flagged frames fall.
  bool enabled = true;
  double drop_per_point = 0.5;  // nats per point
  int window = 10;              // frames
  bool check_first = true;      // search on the first fitted frame too (a wrong start)
  int check_every = 0;          // frames; 0: only on a drop (and the first frame)
  int lookahead = 5;            // next frames tracked to rank the best starts (0: this frame only)
  // Also search where a flagged stretch starts (quality.hpp's lost rule). Off:
  // measured on the well-tracked clips it picks mirror images (docs/measurements.md).
  bool on_lost = false;
  // While the lost rule flags frames, search every this many frames (0: off).
  int lost_every = 0;
  // The 180° / mirrored look-alikes above (off: only the turns below).
  bool look_alikes = true;
  // When the first frame's search replaces the init's fit (the init is not the
  // body's: turned, limbs swapped), a body is also searched for as without an
  // init (auto_init.hpp, the model's size kept); that search's choice starts
  // the run when its summed objective over the motion frames beats the
  // look-alike's, tracked over the same frames, by min_gain_per_point per
  // point. With that margin, by measurement (docs/measurements.md, "The hull search for a
  // rejected init"): the run turned 6.17 -> 3.43 cm and swapped 17.00 -> 3.43;
  // where the look-alike is the body (the capture sample turned, the test
  // walk turned) the search's choice is within the margin and not taken.
  bool hull_search = true;
  // While the lost rule flags frames, the same search (the body as without an
  // init, the model's size kept) on the hull_every-th flagged frame in a row,
  // and every hull_every flagged frames after (0: never); its choice replaces
  // the estimate under the same test and margin as on the first frame. Where
  // the look-alikes and the limb searches stay inside a wrong pose (on 3
  // cameras CMU 01_01 lost hundreds of frames with a knee bent far past its
  // range), the whole body placed again ends the stretch (docs/measurements.md,
  // "A lost stretch searched on the hull"). A search costs 1–2 s for a body,
  // so the short stretches a well-tracked clip is flagged for (the rendered
  // walk's longest is 4 frames) are not searched.
  int hull_every = 10;
  // Small turns (degrees) of the current estimate about the vertical through
  // the root, tried at every search besides the look-alikes: a hull whose
  // torso cross-section is round (the middle of a 4-camera rig) lets the
  // body's heading drift, and EM alone does not climb back.
  std::vector<double> turns_deg;
  // A start replaces the current estimate only when it beats it by this many
  // nats per point, on the frame and summed over the frame and the look-ahead
  // (0: any gain). 0.05 by measurement (docs/measurements.md): at 0 the run from its joints
  // picked a worse pose that fits as well (6.63 cm against 5.98 without
  // recovery); at 0.05 every clip tracked from its joints is as without
  // recovery and the turned and swapped starts come back as at 0.
  double min_gain_per_point = 0.05;
  std::string validate() const;
};

// Limb search (beyond the paper; src/track/recovery.hpp): an upper arm or a
// thigh is symmetric about its long axis, so its twist is seen only through
// the segment hinged below it (the elbow, the knee), and a limb can settle
// with the forearm or shin in the wrong place — folded into the torso's or a
// thigh's voxels — and stay there. A frame where such a limb's hinged segment
// holds fewer than min_support of the points its volume predicts (quality.hpp's
// support) refits that limb twisted about its upper segment's long axis by
// each of twists_deg, and with the hinge below it straightened (a shin folded up
// behind the thigh within the knee's range keeps its fold through every twist:
// the run lost its right ankle by 60-70 cm for 7 frames so), at most every
// `every` frames; a start is kept when it
// beats the estimate by min_gain_per_point on the frame and over the recovery's
// look-ahead (RecoveryOptions::lookahead). Independent of RecoveryOptions::enabled.
// On by default, by measurement (docs/measurements.md, "Limb search"): tracked from four
// starting frames of each clip (scripts/start-spread.py), from the joints and
// without --init, and the walk from colour images from six (with and without
// --init), it was better on 31 of 58 paired runs and worse on 10.
// A limb that has left its own voxels for another segment's (an arm folded
// across the chest into the other arm's) keeps its support there; what gives it
// away is its own voxels, which no segment explains. So a limb is searched too
// when a connected cluster of unexplained points (farther than
// kExplainedMahalanobis from every component) within its reach holds at least
// min_unexplained of the points its hinged segment and what hangs below it
// predict; the limb is then re-aimed at the cluster from its upper joint and
// from its hinge (recovery.hpp). 0 turns that trigger off. Measured (docs/measurements.md,
// "The pelvis segment and the re-aimed limbs"): at 1.0 with a margin of 0.05
// nats per point, better than without on 10 of 11 single runs (one run from
// frame 0 per clip, from the joints and without --init, and the walk from
// colour images); at 0.5, or with the margin at 0.01, CMU 131_02 got worse
// (4.68 -> 5.2-5.7 cm): a ghost volume the arm was re-aimed into fitted
// better. The margin (min_gain_per_point) is the twists' too.
// A hinge (elbow, knee) bent beyond its range by more than the lost rule's
// max_limit_displacement is refitted brought back to the end of its range
// (joint_into_range) on that very frame, due or not: in the run a shin folded
// 130° the wrong way stayed so for the 5 frames to the next search, and the
// leg was lost for good from one start of four (docs/measurements.md, "Speed and the folded
// knee"). Spherical joints are left out: the pelvis twisting past its range
// in a turn is no fold, and no such start was kept.
// With an image agreement (TrackOptions::image_agreement: the silhouettes of
// `kcgmm pipeline`, or `kcgmm track --cameras --silhouettes`), a limb start
// that beats the estimate by only min_gain_with_images (on the frame and over
// the look-ahead) is kept too when the frame's silhouettes agree better with
// it than with the estimate. The voxels alone cannot tell an arm in its own
// voxels from one in a ghost volume beside a wide torso (both gain 0.02-0.04
// nats per point: the colour walk's arm re-aimed right, CMU 01_01's into a
// ghost); the silhouettes can: the projected model's IoU rose in the first
// case and fell in every camera in the second (docs/measurements.md, "Limb starts
// confirmed by the silhouettes").
struct LimbSearchOptions {
  bool enabled = true;
  std::vector<double> twists_deg = {-90, 90, 180};
  double min_support = 0.3;
  double min_unexplained = 1.0;
  int every = 5;  // frames
  // A limb that had its support on the last frame and lacks it on this one is
  // searched on this frame, due by `every` or not (the run's right shin left
  // its voxels at frame 28 and stayed off them, the ankle 61-70 cm away, to
  // the search due at frame 30; docs/measurements.md, "A limb searched when it loses its
  // support").
  bool at_loss = true;
  double min_gain_per_point = 0.05;
  double min_gain_with_images = 0.02;  // <= min_gain_per_point
  std::string validate() const;
};

// How well a pose agrees with frame `index`'s images beyond its voxels, higher
// better (silhouette_agreement, kcgmm/carve/silhouette_agreement.hpp: the mean
// IoU over the cameras of the projected model with the silhouettes).
using ImageAgreement = std::function<double(std::size_t index, const Pose& pose)>;

struct TrackOptions {
  EmOptions em;
  RecoveryOptions recovery;
  LimbSearchOptions limb_search;
  std::size_t first_frame = 0;
  std::size_t max_frames = 0;  // 0: all
  // Capture rate (Hz): track_to_file gives each record "time" = index /
  // frame_rate (poses.hpp). 0: unknown, no time.
  double frame_rate = 0;
  // Motion prediction for the warm start (beyond the paper, which starts each
  // frame from the last estimate): each component is moved on by
  // motion_prediction times its motion between the last two fitted frames,
  //   μ ← μ_t + g (μ_t − μ_{t−1}),   R ← exp(g log(R_t R_{t−1}ᵀ)) R_t,
  // g = motion_prediction (1: constant velocity, the default by measurement:
  // docs/measurements.md "Speed"; 0: off, the paper's start). Not applied after an empty or
  // lost frame (its motion is not trusted).
  double motion_prediction = 1;
  // The rule that marks a frame lost (quality.hpp); every frame's quality is
  // measured after EM.
  LostRule lost_rule;
  // A frame that the parameter test (EmOptions::parameter_tolerance) stopped
  // and the lost rule flags is fitted on by the objective test alone: the
  // test's early stop is kept for the frames that look right (docs/measurements.md, "The
  // parameter test and the flagged frames"). No effect with the test off.
  bool full_fit_when_lost = true;
  // The reported joints' convention (joint_convention.hpp): empty, the
  // model's; from an init of joints, the user's (joint_convention_from_init).
  // Only the records' "joints" move; segments, EM and quality are the model's.
  JointConvention joint_convention;
  // Empty: the voxels only. Otherwise the limb search's second margin
  // (LimbSearchOptions::min_gain_with_images) is open to the starts it prefers.
  ImageAgreement image_agreement;
  std::string validate() const;
};

// The start for the next frame from the last two estimates (motion_prediction).
Pose predict_pose(const Pose& previous, const Pose& current, double gain);

// Where a run starts: the start pose (an init, an auto-init, a chunk's start)
// and, for a run continued after records it wrote earlier (track --resume, a
// cut-off batch chunk: resume.hpp), those records: frames
// first_frame − done.size() … first_frame − 1 in order, written by a run with
// this start and these options. What tracking carries from frame to frame is
// rebuilt from them — the last pose, motion prediction's last two estimates,
// recovery's window of objectives and its last good pose — so the continued
// frames are those the uninterrupted run would have given (bit for bit: the
// records hold every number to round-trip precision).
struct TrackStart {
  TrackStart(Pose start) : pose(std::move(start)) {}  // a fresh start (implicit: a Pose is a start)
  TrackStart(Pose start, std::span<const PoseRecord> records, std::string records_file = "")
      : pose(std::move(start)), done(records), file(std::move(records_file)) {}
  Pose pose;
  std::span<const PoseRecord> done;  // not owned: outlives the track() call
  std::string file;                  // the records' file, named in errors
};

struct FrameResult {
  std::size_t index = 0;  // position in the source
  std::string name;
  Pose pose;
  EmReport report;
  FitQuality quality;      // measured after EM (quality.hpp)
  bool predicted = false;  // the start was moved by motion prediction
  bool empty = false;      // no voxels: previous pose carried forward
  bool recovered = false;  // the pose came from the recovery search (RecoveryOptions)
  bool searched = false;   // a recovery or limb search ran on this frame
  std::string recovery;    // which start won it, e.g. "last good pose turned 180 deg"
  std::size_t num_points = 0;
};

// A frame's warning without its numbers (outside the names it quotes, '...'),
// each as '#': "segment 'torso' explains almost no points (#)". Warnings of one
// kind come back frame after frame on a thin hull; the command line and the
// Python module print a kind once and count the rest.
std::string warning_kind(const std::string& warning);

// The poses-file record of a tracked frame: make_record(model, pose, frame) of
// poses.hpp plus the frame's diagnostics (EM report, residuals, quality,
// source, recovery), its joints in `convention` (joint_convention.hpp).
PoseRecord make_record(const Model& model, const FrameResult& result, long frame,
                       const JointConvention& convention = {});

struct TrackSummary {
  std::size_t frames = 0;
  std::size_t empty_frames = 0;
  std::size_t lost_frames = 0;  // frames the lost rule flagged (empty ones included)
  std::size_t recovered_frames = 0;
  std::size_t searches = 0;  // recovery and limb searches run (RecoveryOptions, LimbSearchOptions)
  std::size_t warnings = 0;
  double mean_objective = 0;
  double mean_iterations = 0;  // EM steps per fitted frame
  double mean_e_steps = 0;     // E-steps per fitted frame (EM steps + SQUAREM jumps tried)
  double seconds = 0;
};

using FrameCallback = std::function<void(const FrameResult&)>;
// Called after each frame with (frames done, frames total).

// Tracks from `start`; `on_frame` is called as soon as each frame is done (the
// caller streams it to disk). A frame that fails to load throws InputError
// after every earlier frame has been handed out.
TrackSummary track(const Model& model, const FrameSource& frames, const TrackStart& start, const TrackOptions& options,
                   const FrameCallback& on_frame, const ProgressCallback& progress = {});

// track() with every frame's record (make_record of poses.hpp) appended to the
// JSON-lines file `out_path` as soon as the frame is done, and flushed, so an
// interrupted run keeps every finished frame. The file is created (emptied)
// before the first frame; `on_frame`, when given, is called after the frame's
// line is written, and sent to `stream` when one is given (stream.hpp). What
// `kcgmm track`, `pipeline` and `batch` write.
TrackSummary track_to_file(const Model& model, const FrameSource& frames, const TrackStart& start,
                           const TrackOptions& options, const std::string& out_path, const FrameCallback& on_frame = {},
                           const ProgressCallback& progress = {},
                           bool append = false,  // append: continue the file (track --resume)
                           PoseStream* stream = nullptr);

// The joint convention of an init of joints (joint_convention.hpp), its
// reference pose the first frame (options.first_frame) fitted from `start` as
// track() fits it, recovery off. With options.recovery on (and check_first),
// that frame is also searched as track() will search it, look-ahead included;
// when a look-alike replaces the init's fit, no offset is estimated
// (JointConvention::not_estimated says why): the init's joints are not where
// the body is. Deterministic, so a resumed run and every
// chunk of a batch that compute it from the same init and first frame get the
// same offsets. Throws as track() and estimate_joint_convention().
//
// `later`: an init's joints on frames after the first (key k: frame
// options.first_frame + k, k >= 1), as OpenSim's scaling averages its markers
// over a time range. The run from `start` goes on over them (recovery off),
// the offsets are measured at each of those frames too, and each offset's
// components are the median over the frames (JointConvention::frames counts
// them); a frame whose fit has the init's left and right the other way round is
// left out. One frame's fit noise is otherwise baked into every record.
JointConvention joint_convention_from_init(const Model& model, const FrameSource& frames, const Pose& start,
                                           const TrackOptions& options, const std::map<std::string, Vec3>& joints,
                                           const JointConventionOptions& convention = {},
                                           const std::map<std::size_t, std::map<std::string, Vec3>>& later = {});

}  // namespace kcgmm
