/* Benchmark of move recognition on the tracker's estimates (issue: gesture precision and
 * recall): the test clips of libcore/gesture/test_clips.h, each played once through the real
 * chain
 *
 *   mocapsrc motion=CLIP background=scene noise=2 ! video/x-raw,width=320,height=240 !
 *   bgsubtract ! silpyramid ! treefilter ! gesture pose=estimate ! gesture pose=truth !
 *   poseeval ! fakesink
 *
 * so that one run gives the moves recognised in treefilter's estimates, those in mocapsrc's
 * ground truth (the reference: build/libcore/gesture_eval), and the tracker's error. Both are
 * scored as gesture_eval scores them (mocap::scoreGestures) and printed side by side, move by
 * move and clip by clip. To show why a move is or is not recognised, the same poses, taken off
 * the buffers, go through the recogniser once more and the features its moves hinge on are
 * printed for truth and estimate.
 *
 *   bench-gesture [--moves-only] [--tree FILE] [--treefilter "PROP=VALUE ..."] [CLIP...]
 *
 * --treefilter: more properties for treefilter (an experiment's, e.g. fit-limbs=true).
 * CLIP: a test clip's name (crouch, all-moves, 13_29, ...); by default all of them. The
 * clips that would leave the picture are filmed from 6 m instead of 4 m (run_clip).
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include <gst/gst.h>

#include "gst/mocap/mocapmeta.h"
#include "plugin.h"
#include "posesample.h"

#include "gesture/evaluation.h"
#include "gesture/test_clips.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <limits>
#include <string>
#include <vector>

namespace {

using mocap::Gesture;
using mocap::GestureScore;
using mocap::Move;
using mocap::PoseSample;

/* Seconds of empty street before the person appears, for bgsubtract to learn (30 frames). */
constexpr double kLeadIn = 1.5;

/* One clip's run: what each gesture element posted, the poses each read, poseeval's result. */
struct ClipRun {
  bool ok = false;
  std::string error;
  std::vector<Gesture> truth_found, estimate_found;
  std::vector<PoseSample> truth_poses, estimate_poses;
  guint frames = 0, estimated = 0, lost = 0;
  double err2d = 0, mpjpe = 0;
  std::string verdict;
};

/* Clip time (s) of a buffer time: the clip starts after the lead-in. */
double
clip_time (guint64 t)
{
  return (double) t / GST_SECOND - kLeadIn;
}

/* Both poses of every buffer that reaches the sink, as the gesture elements read them. */
GstPadProbeReturn
on_buffer (GstPad *, GstPadProbeInfo * info, gpointer data)
{
  ClipRun *run = (ClipRun *) data;
  GstBuffer *buffer = GST_PAD_PROBE_INFO_BUFFER (info);
  const GstMocapPoseMeta *truth = gst_buffer_get_mocap_pose_meta (buffer, TRUE);
  const GstMocapPoseMeta *estimate = gst_buffer_get_mocap_pose_meta (buffer, FALSE);
  if (truth && estimate) {
    const double t = clip_time (GST_BUFFER_PTS (buffer));
    run->truth_poses.push_back (mocap::gst::poseSample (*truth, t));
    run->estimate_poses.push_back (mocap::gst::poseSample (*estimate, t));
  }
  return GST_PAD_PROBE_OK;
}

bool
read_gesture (const GstStructure * s, Gesture & g)
{
  const gchar *name = gst_structure_get_string (s, "name");
  const std::optional<Move> move = name ? mocap::moveFromName (name) : std::nullopt;
  guint64 start = 0, end = 0;
  gdouble confidence = 0;
  if (!move || !gst_structure_get_uint64 (s, "start", &start) ||
      !gst_structure_get_uint64 (s, "timestamp", &end) ||
      !gst_structure_get_double (s, "confidence", &confidence))
    return false;
  g.move = *move;
  g.start = clip_time (start);
  g.end = clip_time (end);
  g.confidence = (float) confidence;
  return true;
}

ClipRun
run_clip (const mocap::test::AnnotatedClip & clip, const std::string & tree,
    const std::string & treefilter_extra)
{
  ClipRun run;
  /* These clips travel towards the camera or sideways: from the default 4 m, 17-73 % of their
   * frames have a joint outside the 320x240 picture (02_02_daz ends behind the camera). From
   * 6 m, as bench-tracking places 01_01 and 12_03, they stay in view: 01_03, 10_01, 131_01
   * and 131_02 entirely, the others but for 10-22 % of their frames. */
  static const char *const kTravelling[] = {"01_01", "01_03", "02_02_daz", "03_03_daz",
    "10_01", "12_03", "131_01", "131_02", "131_03"};
  const bool travels = std::find (std::begin (kTravelling), std::end (kTravelling),
      clip.name) != std::end (kTravelling);
  char lead_in[32];
  g_ascii_dtostr (lead_in, sizeof lead_in, kLeadIn);
  const std::string description = "mocapsrc motion=\"" + clip.path + "\" lead-in=" + lead_in +
      " background=scene noise=2 seed=7" + (travels ? " camera-distance=6000" : "") +
      " ! video/x-raw,width=320,height=240,framerate=30/1 ! bgsubtract ! silpyramid ! "
      "treefilter post-messages=false" + (tree.empty ()? "" : " tree=\"" + tree + "\"") +
      (treefilter_extra.empty ()? "" : " " + treefilter_extra) +
      " ! gesture name=estimate pose=estimate ! gesture name=truth pose=truth ! poseeval ! "
      "fakesink name=sink sync=false";
  GError *error = NULL;
  GstElement *pipeline = gst_parse_launch (description.c_str (), &error);
  if (!pipeline) {
    run.error = error ? error->message : "cannot build the pipeline";
    g_clear_error (&error);
    return run;
  }
  GstElement *sink = gst_bin_get_by_name (GST_BIN (pipeline), "sink");
  GstPad *pad = gst_element_get_static_pad (sink, "sink");
  gst_pad_add_probe (pad, GST_PAD_PROBE_TYPE_BUFFER, on_buffer, &run, NULL);
  gst_object_unref (pad);
  gst_object_unref (sink);

  gst_element_set_state (pipeline, GST_STATE_PLAYING);
  GstBus *bus = gst_element_get_bus (pipeline);
  bool evaluated = false;
  for (;;) {
    GstMessage *msg = gst_bus_timed_pop_filtered (bus, GST_CLOCK_TIME_NONE,
        (GstMessageType) (GST_MESSAGE_EOS | GST_MESSAGE_ERROR | GST_MESSAGE_ELEMENT));
    if (GST_MESSAGE_TYPE (msg) == GST_MESSAGE_ELEMENT) {
      const GstStructure *s = gst_message_get_structure (msg);
      Gesture g;
      if (gst_structure_has_name (s, "gesture") && read_gesture (s, g)) {
        if (g_strcmp0 (GST_MESSAGE_SRC_NAME (msg), "truth") == 0)
          run.truth_found.push_back (g);
        else
          run.estimate_found.push_back (g);
      } else if (gst_structure_has_name (s, "poseeval")) {
        gst_structure_get_uint (s, "frames", &run.frames);
        gst_structure_get_uint (s, "estimated", &run.estimated);
        gst_structure_get_uint (s, "lost", &run.lost);
        gst_structure_get_double (s, "err2d-px", &run.err2d);
        gst_structure_get_double (s, "mpjpe-mm", &run.mpjpe);
        const gchar *verdict = gst_structure_get_string (s, "verdict");
        run.verdict = verdict ? verdict : "";
        evaluated = true;
      }
      gst_message_unref (msg);
      continue;
    }
    if (GST_MESSAGE_TYPE (msg) == GST_MESSAGE_ERROR) {
      GError *err = NULL;
      gst_message_parse_error (msg, &err, NULL);
      run.error = err->message;
      g_error_free (err);
    } else if (!evaluated) {
      run.error = "no poseeval message at the end of the stream";
    }
    gst_message_unref (msg);
    break;
  }
  run.ok = run.error.empty ();
  gst_object_unref (bus);
  gst_element_set_state (pipeline, GST_STATE_NULL);
  gst_object_unref (pipeline);
  return run;
}

int
total (const std::array<int, mocap::kNumMoves> &counts)
{
  int sum = 0;
  for (int c : counts)
    sum += c;
  return sum;
}

void
print_scores (const GestureScore & truth, const GestureScore & estimate)
{
  std::printf ("| move | performed | truth: recognised | correct | false | missed | precision | "
      "recall | estimate: recognised | correct | false | missed | precision | recall |\n");
  std::printf ("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (int m = 0; m <= mocap::kNumMoves; m++) {
    const bool all = m == mocap::kNumMoves;
    const Move move = static_cast<Move> (all ? 0 : m);
    std::printf ("| %s | %d ", all ? "all" : mocap::moveName (move),
        all ? total (truth.expected) : truth.expected[m]);
    for (const GestureScore *s : {&truth, &estimate}) {
      const int recognised = all ? total (s->recognised) : s->recognised[m];
      const int correct = all ? total (s->true_positives) : s->true_positives[m];
      const int expected = all ? total (s->expected) : s->expected[m];
      std::printf ("| %d | %d | %d | %d | %.2f | %.2f ", recognised, correct,
          recognised - correct, expected - correct, all ? s->precision () :
          s->precision (move), all ? s->recall () : s->recall (move));
    }
    std::printf ("|\n");
  }
}

/* What the recogniser's moves hinge on, over one clip's poses within [from, to] (clip
 * seconds), in the units of features.h. */
struct FeatureSummary {
  int poses = 0, tracked = 0;
  float min_hip_height = std::numeric_limits<float>::infinity ();
  float max_drop = 0;           /* the hips below their level when last standing */
  float stood = -std::numeric_limits<float>::infinity ();  /* hip height, the 3 s before */
  double longest_low = 0;       /* the longest time crouch-low: low enough, and dropped */
  float max_both_raised = -std::numeric_limits<float>::infinity ();
  float raised_lateral = 0;     /* the wrists' reach to their own sides then (the lower) */
  float min_higher_arm = std::numeric_limits<float>::infinity ();  /* arms down: the higher */
  float max_right_height = -std::numeric_limits<float>::infinity ();
  float max_left_height = -std::numeric_limits<float>::infinity ();
  float max_both_lateral = -std::numeric_limits<float>::infinity ();
  float min_chest = std::numeric_limits<float>::infinity ();
  int stances = 0;              /* poses with both feet down */
  float sideways = 0;           /* the feet's midpoint, last stance - first, along the left */
};

FeatureSummary
summarise_features (const std::vector<PoseSample> &poses, double from, double to)
{
  FeatureSummary f;
  mocap::GestureRecogniser recogniser;
  const mocap::GestureOptions & o = recogniser.options ();
  double low_since = -1;
  std::optional<float> stand_level;
  std::optional<glm::vec2> left, first_stance;
  for (const PoseSample & p : poses) {
    recogniser.update (p);
    const std::optional<mocap::PoseFeatures> & features = recogniser.lastFeatures ();
    const bool tracked = p.state == mocap::PoseState::kTracking && features;
    /* as GestureRecogniser's crouch: the hips' level when last standing, from any time */
    if (tracked && features->hip_height >= o.stand_min_hip_height)
      stand_level = features->hips_level;
    if (tracked && p.time >= from - 3 && p.time < from)
      f.stood = std::max (f.stood, features->hip_height);
    if (p.time < from || p.time > to)
      continue;
    f.poses++;
    if (!tracked) {
      low_since = -1;
      continue;
    }
    const mocap::PoseFeatures & x = *features;
    f.tracked++;
    f.min_hip_height = std::min (f.min_hip_height, x.hip_height);
    const float drop = stand_level ? *stand_level - x.hips_level : 0.0f;
    f.max_drop = std::max (f.max_drop, drop);
    if (x.hip_height <= o.crouch_max_hip_height && drop >= o.crouch_min_drop) {
      if (low_since < 0)
        low_since = p.time;
      f.longest_low = std::max (f.longest_low, p.time - low_since);
    } else {
      low_since = -1;
    }
    const float lower = std::min (x.arms[0].height, x.arms[1].height);
    if (lower > f.max_both_raised)
      f.raised_lateral = std::min (x.arms[0].lateral, x.arms[1].lateral);
    f.max_both_raised = std::max (f.max_both_raised, lower);
    f.min_higher_arm = std::min (f.min_higher_arm, std::max (x.arms[0].height,
            x.arms[1].height));
    f.max_right_height = std::max (f.max_right_height, x.arms[1].height);
    f.max_left_height = std::max (f.max_left_height, x.arms[0].height);
    f.max_both_lateral = std::max (f.max_both_lateral, std::min (x.arms[0].lateral,
            x.arms[1].lateral));
    f.min_chest = std::min (f.min_chest, std::max (x.arms[0].chest, x.arms[1].chest));
    if (std::fabs (x.feet_height_difference) <= o.stance_max_feet_height) {
      const glm::vec2 middle = 0.5f * (x.ankles_ground[0] + x.ankles_ground[1]);
      if (!first_stance)
        first_stance = middle, left = x.left_ground;
      f.sideways = glm::dot (middle - *first_stance, *left);
      f.stances++;
    }
  }
  return f;
}

/* The features `move` is recognised from, with their thresholds (GestureOptions). */
std::string
describe_features (Move move, const FeatureSummary & f)
{
  char text[160];
  if (!f.tracked)
    return "no tracked pose";
  switch (move) {
    case Move::kCrouch:
      std::snprintf (text, sizeof text, "hips down to %.2f, dropped %.2f; low for %.2f s",
          f.min_hip_height, f.max_drop, f.longest_low);
      if (std::isfinite (f.stood))
        std::snprintf (text + std::strlen (text), sizeof text - std::strlen (text),
            "; up to %.2f in the 3 s before", f.stood);
      break;
    case Move::kRaiseLowerArms:
      std::snprintf (text, sizeof text, "both wrists up to %.2f, out %.2f; both down to %.2f",
          f.max_both_raised, f.raised_lateral, f.min_higher_arm);
      break;
    case Move::kSwingRightArm:
      std::snprintf (text, sizeof text, "right wrist up to %.2f, left up to %.2f",
          f.max_right_height, f.max_left_height);
      break;
    case Move::kTransfigure:
      std::snprintf (text, sizeof text, "both out to %.2f, both within %.2f of the chest",
          f.max_both_lateral, f.min_chest);
      break;
    case Move::kSidestepLeft:
    case Move::kSidestepRight:
      std::snprintf (text, sizeof text, "feet down in %d%%, moved %+.2f to the left",
          f.tracked ? 100 * f.stances / f.tracked : 0, f.sideways);
      break;
  }
  std::string out = text;
  if (f.tracked < f.poses)
    out += " (" + std::to_string (f.tracked) + " of " + std::to_string (f.poses) + " tracked)";
  return out;
}

}  // namespace

int
main (int argc, char **argv)
{
  mocap_bench::use_build_tree_plugin ();
  gst_init (&argc, &argv);
  mocap_bench::require_elements ("mocapsrc", "bgsubtract", "silpyramid", "treefilter",
      "gesture", "poseeval", NULL);
  g_setenv ("LP_NUM_THREADS", "0", FALSE);      /* llvmpipe on the calling thread */

  std::string tree, treefilter_extra;
  bool moves_only = false;
  std::vector<std::string> names;
  for (int i = 1; i < argc; i++) {
    const std::string a = argv[i];
    if (a == "--tree" && i + 1 < argc)
      tree = argv[++i];
    else if (a == "--treefilter" && i + 1 < argc)
      treefilter_extra = argv[++i];
    else if (a == "--moves-only")
      moves_only = true;
    else if (a.rfind ("-", 0) == 0) {
      std::fprintf (stderr, "%s %s\nusage: %s [--moves-only] [--tree FILE] "
          "[--treefilter \"PROP=VALUE ...\"] [CLIP...]\n",
          a == "--tree" || a == "--treefilter" ? "a value is needed after" : "unknown option",
          a.c_str (), argv[0]);
      return 2;
    } else
      names.push_back (a);
  }

  try {
    std::vector<mocap::test::AnnotatedClip> all = mocap::test::moveClips ();
    if (!moves_only)
      for (const mocap::test::AnnotatedClip & c : mocap::test::cmuClips ())
        all.push_back (c);
    std::vector<mocap::test::AnnotatedClip> clips;
    for (const mocap::test::AnnotatedClip & c : all)
      if (names.empty () || std::find (names.begin (), names.end (), c.name) != names.end ())
        clips.push_back (c);
    for (const std::string & n : names)
      if (std::none_of (clips.begin (), clips.end (), [&] (const auto & c) {
            return c.name == n;}
          )) {
        std::fprintf (stderr, "%s is not one of the test clips (libcore/gesture/test_clips.h)"
            "\n", n.c_str ());
        return 2;
      }

    std::printf ("bench-gesture: %zu clips through mocapsrc background=scene noise=2 ! 320x240 "
        "! bgsubtract ! silpyramid ! treefilter ! gesture; %u cores; %s\n\n", clips.size (),
        g_get_num_processors (), gst_version_string ());
    GestureScore truth_total, estimate_total;
    std::vector<std::pair<mocap::test::AnnotatedClip, ClipRun>> runs;
    for (const mocap::test::AnnotatedClip & clip : clips) {
      ClipRun run = run_clip (clip, tree, treefilter_extra);
      if (!run.ok) {
        std::fprintf (stderr, "%s: %s\n", clip.name.c_str (), run.error.c_str ());
        return 1;
      }
      truth_total += mocap::scoreGestures (clip.moves, run.truth_found);
      estimate_total += mocap::scoreGestures (clip.moves, run.estimate_found);
      std::printf ("%-16s %4u frames, err2d %5.2f px, %3u lost: truth %s; estimate %s\n",
          clip.name.c_str (), run.frames, run.err2d, run.lost,
          mocap::test::describe (run.truth_found).c_str (),
          mocap::test::describe (run.estimate_found).c_str ());
      std::fflush (stdout);
      runs.push_back ({clip, std::move (run)});
    }

    std::printf ("\n## Moves recognised in the truth and in the estimates\n\n");
    print_scores (truth_total, estimate_total);

    std::printf ("\n## The tracker on each clip (poseeval)\n\n"
        "| clip | frames | tracked | lost | err2d px | MPJPE mm | verdict | truth | estimate |\n"
        "|---|---|---|---|---|---|---|---|---|\n");
    double sum2d = 0, weighted2d = 0;
    guint frames = 0;
    for (const auto & [clip, run] : runs) {
      std::printf ("| %s | %u | %u | %u | %.2f | %.1f | %s | %s | %s |\n", clip.name.c_str (),
          run.frames, run.estimated, run.lost, run.err2d, run.mpjpe, run.verdict.c_str (),
          mocap::test::describe (run.truth_found).c_str (),
          mocap::test::describe (run.estimate_found).c_str ());
      sum2d += run.err2d;
      weighted2d += run.err2d * run.frames;
      frames += run.frames;
    }
    if (!runs.empty ())
      std::printf ("\nmean err2d: %.2f px over the %zu clips, %.2f px over their %u frames\n",
          sum2d / runs.size (), runs.size (), frames ? weighted2d / frames : 0.0, frames);

    std::printf ("\n## What each performed move hinges on (features.h units; recognised "
        "when: crouch, the hips <= 0.55 and dropped >= 0.2 below their level when last up at "
        ">= 0.85, for 0.35 s; raise-lower-arms, both "
        "wrists >= 0.3, out >= -0.15, and both <= -0.3 within 1 s; swing-right-arm, the right wrist from <= -0.3 to >= 0.7 in 0.7 s, the "
        "left <= -0.2; transfigure, both out >= 0.7, then both within 0.45 of the chest; "
        "sidestep, both feet down, then down again >= 0.3 to the side)\n\n"
        "| clip | move | s | truth | estimate |\n|---|---|---|---|---|\n");
    for (const auto & [clip, run] : runs)
      for (const mocap::ExpectedMove & e : clip.moves) {
        const double to = std::min (e.to, run.truth_poses.empty ()? 0.0 :
            run.truth_poses.back ().time);
        std::printf ("| %s | %s | %.1f-%.1f | %s | %s |\n", clip.name.c_str (),
            mocap::moveName (e.move), e.from, to, describe_features (e.move,
                summarise_features (run.truth_poses, e.from, e.to)).c_str (),
            describe_features (e.move, summarise_features (run.estimate_poses, e.from,
                    e.to)).c_str ());
      }
  } catch (const std::exception & e) {
    std::fprintf (stderr, "bench-gesture: %s\n", e.what ());
    return 1;
  }
  return 0;
}
