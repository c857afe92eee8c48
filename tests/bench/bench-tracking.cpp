/* Benchmarks of the tracker (issue: treefilter): programs that print tables.
 *
 *   bench-tracking figure4 [--clip BVH] [--tree FILE] [--verbose] [--only nwxor+dm2]
 *       The paper's Figure 4: a tracked arm swing, 24 runs (speeds, noise, clothing jitter,
 *       seeds, camera offsets), for wXOR and nwXOR x DM1 and DM2: fail / error / success.
 *   bench-tracking accuracy [--tree FILE] [--seeds N] [CLIP...]
 *       Clips the default tree has not seen, over the bundled street with sensor noise:
 *       err2d-px, mpjpe-mm, pck per clip. With --seeds N, each clip again with N − 1 more
 *       seeds of mocapsrc (its noise and clothing jitter): the spread of each clip's error,
 *       which tells a change that helps from one that moves a chaotic track by chance.
 *   bench-tracking edges [--tree FILE]
 *       The person at the frame's edges: a walk towards the camera until the frame cuts the
 *       feet off (and, from 5 m, more), a sidestep out of the picture: frames posed, err2d-px.
 *   bench-tracking speed [--tree FILE] [--sizes 5000,20000] [--frames N]
 *       treefilter ms/frame (median, p95) with trees of several sizes, pinned to one core;
 *       and the whole chain bgsubtract ! silpyramid ! treefilter at 640x480, on one core and
 *       then on every core with a queue before treefilter.
 *
 * --treefilter "PROP=VALUE ..." and --bgsubtract "PROP=VALUE ..." add properties to those
 * elements in every mode (an experiment's, e.g. --treefilter fit-limbs=true).
 *
 * With --csv DIR each mode also writes its tables as DIR/figure4.csv, DIR/accuracy.csv,
 * DIR/speed-trees.csv and DIR/speed-chain.csv (tests/bench/csv.h), which
 * tests/bench/plot-benchmarks draws.
 *
 * Every run is a real pipeline: mocapsrc (ground truth) ! bgsubtract ! silpyramid ! treefilter
 * ! poseeval; the verdict thresholds are poseeval's (docs/elements/poseeval.md).
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include <gst/app/gstappsink.h>
#include <gst/app/gstappsrc.h>
#include <gst/gst.h>

#include "csv.h"
#include "plugin.h"

#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

std::string data_dir;
/* --treefilter: more properties for treefilter in every mode (an experiment's) */
std::string treefilter_extra;
/* --bgsubtract: more properties for bgsubtract in every mode */
std::string bgsubtract_extra;

/* " PROPS" of an element, or nothing */
std::string
extra (const std::string & properties)
{
  return properties.empty ()? "" : " " + properties;
}
std::string csv_dir;            /* --csv: where to write the tables; empty: nowhere */

/* Writes `table` as csv_dir/<name>.csv when --csv was given, with where and when it was
 * measured as its first comment. */
bool
save_csv (const std::string & name, const std::string & what, mocap_bench::CsvTable table)
{
  if (csv_dir.empty ())
    return true;
  table.comments.insert (table.comments.begin (), {"bench-tracking: " + what, "measured " +
          mocap_bench::csv_today () + " on " + std::to_string (g_get_num_processors ()) +
          " cores; " + gst_version_string ()});
  return mocap_bench::write_csv (csv_dir, name, table);
}

std::string
data (const std::string & relative)
{
  return data_dir + "/" + relative;
}

struct Eval {
  bool ok = false;
  std::string error;
  guint frames = 0, estimated = 0, lost = 0;
  double err2d = 0, mpjpe = 0, pck = 0;
  std::string verdict;
  std::vector<std::string> joints;            /* poseeval's joints ... */
  std::vector<double> joint_mpjpe;            /* ... and each one's 3D error, mm */
};

/* Runs a pipeline ending in poseeval ! fakesink to EOS and reads poseeval's message. */
Eval
run_eval (const std::string & description)
{
  Eval e;
  GError *error = NULL;
  GstElement *pipeline = gst_parse_launch (description.c_str (), &error);
  if (!pipeline) {
    e.error = error ? error->message : "cannot build the pipeline";
    g_clear_error (&error);
    return e;
  }
  gst_element_set_state (pipeline, GST_STATE_PLAYING);
  GstBus *bus = gst_element_get_bus (pipeline);
  for (;;) {
    GstMessage *msg = gst_bus_timed_pop_filtered (bus, GST_CLOCK_TIME_NONE,
        (GstMessageType) (GST_MESSAGE_EOS | GST_MESSAGE_ERROR | GST_MESSAGE_ELEMENT));
    if (GST_MESSAGE_TYPE (msg) == GST_MESSAGE_ELEMENT) {
      const GstStructure *s = gst_message_get_structure (msg);
      if (gst_structure_has_name (s, "poseeval")) {
        gst_structure_get_uint (s, "frames", &e.frames);
        gst_structure_get_uint (s, "estimated", &e.estimated);
        gst_structure_get_uint (s, "lost", &e.lost);
        gst_structure_get_double (s, "err2d-px", &e.err2d);
        gst_structure_get_double (s, "mpjpe-mm", &e.mpjpe);
        gst_structure_get_double (s, "pck", &e.pck);
        e.verdict = gst_structure_get_string (s, "verdict");
        const GValue *names = gst_structure_get_value (s, "joints");
        const GValue *errors = gst_structure_get_value (s, "joint-mpjpe-mm");
        if (names && errors && gst_value_array_get_size (names) == gst_value_array_get_size (errors))
          for (guint j = 0; j < gst_value_array_get_size (names); j++) {
            e.joints.push_back (g_value_get_string (gst_value_array_get_value (names, j)));
            e.joint_mpjpe.push_back (g_value_get_double (gst_value_array_get_value (errors, j)));
          }
        e.ok = true;
      }
      gst_message_unref (msg);
      continue;
    }
    if (GST_MESSAGE_TYPE (msg) == GST_MESSAGE_ERROR) {
      GError *err = NULL;
      gst_message_parse_error (msg, &err, NULL);
      e.ok = false;
      e.error = err->message;
      g_error_free (err);
    }
    gst_message_unref (msg);
    break;
  }
  gst_object_unref (bus);
  gst_element_set_state (pipeline, GST_STATE_NULL);
  gst_object_unref (pipeline);
  return e;
}

std::string
tree_property (const std::string & tree)
{
  return tree.empty () ? "" : " tree=\"" + tree + "\"";
}

/* The chain from a mocapsrc description to poseeval. */
std::string
tracking_pipeline (const std::string & source, const std::string & distance,
    const std::string & dynamics, const std::string & tree)
{
  return source + " ! video/x-raw,width=320,height=240,framerate=30/1 ! "
      "bgsubtract learn-frames=30" + extra (bgsubtract_extra) + " ! silpyramid distance=" +
      distance + " ! treefilter post-messages=false dynamics=" + dynamics + tree_property (tree) +
      extra (treefilter_extra) + " ! poseeval ! fakesink sync=false";
}

int
figure4 (const std::string & clip, const std::string & tree, bool verbose,
    const std::string & only)
{
  /* 24 runs: 3 speeds x 2 noise levels x 2 clothing jitters x 2 seeds, the camera a little off
   * centre every other seed */
  struct Run {
    double speed, noise, jitter;
    int seed;
    double lateral;
  };
  std::vector<Run> runs;
  for (double speed : {0.75, 1.0, 1.5})
    for (double noise : {0.0, 5.0})
      for (double jitter : {0.0, 15.0})
        for (int seed : {1, 2})
          runs.push_back ({speed, noise, jitter, seed, seed == 2 ? 250.0 : 0.0});
  const std::vector<std::pair<std::string, std::string>> configs = {
    {"wxor", "dm1"}, {"wxor", "dm2"}, {"nwxor", "dm1"}, {"nwxor", "dm2"},
  };
  std::printf ("Figure 4: %s, %zu runs each (speed x noise x jitter x seed)\n", clip.c_str (),
      runs.size ());
  std::printf ("%-14s %6s %6s %8s %10s %10s\n", "distance+dyn", "fail", "error", "success",
      "err2d px", "mpjpe mm");
  mocap_bench::CsvTable table;
  table.columns = {"distance", "dynamics", "runs", "fail", "error", "success", "err2d_px",
    "mpjpe_mm"};
  for (const auto & [distance, dynamics] : configs) {
    if (!only.empty () && only != distance + "+" + dynamics)
      continue;
    int fail = 0, error = 0, success = 0;
    double sum2d = 0, sum3d = 0;
    int measured = 0;
    for (const Run & r : runs) {
      char source[512];
      std::snprintf (source, sizeof source, "mocapsrc motion=\"%s\" lead-in=1.5 speed=%.2f "
          "noise=%.1f jitter=%.1f seed=%d camera-lateral=%.0f background=scene",
          clip.c_str (), r.speed, r.noise, r.jitter, r.seed, r.lateral);
      const Eval e = run_eval (tracking_pipeline (source, distance, dynamics, tree));
      if (!e.ok) {
        std::fprintf (stderr, "run failed: %s\n", e.error.c_str ());
        return 1;
      }
      fail += e.verdict == "fail";
      error += e.verdict == "error";
      success += e.verdict == "success";
      sum2d += e.err2d;
      sum3d += e.mpjpe;
      ++measured;
      if (verbose)
        std::printf ("  %s+%s speed %.2f noise %.0f jitter %.0f seed %d: %s (%.2f px, %.0f mm, "
            "%u lost)\n", distance.c_str (), dynamics.c_str (), r.speed, r.noise, r.jitter,
            r.seed, e.verdict.c_str (), e.err2d, e.mpjpe, e.lost);
    }
    std::printf ("%-14s %6d %6d %8d %10.2f %10.1f\n", (distance + "+" + dynamics).c_str (), fail,
        error, success, sum2d / measured, sum3d / measured);
    std::fflush (stdout);
    table.rows.push_back ({distance, dynamics, std::to_string (measured), std::to_string (fail),
        std::to_string (error), std::to_string (success),
        mocap_bench::csv_number (sum2d / measured, 2),
        mocap_bench::csv_number (sum3d / measured, 1)});
  }
  gchar *name = g_path_get_basename (clip.c_str ());
  const std::string what = "figure4, " + std::string (name) + ", " +
      std::to_string (runs.size ()) + " runs a configuration";
  g_free (name);
  return save_csv ("figure4", what, table) ? 0 : 1;
}

/* mocapsrc as the held-out clips have it: over the bundled street, noise 3, jitter 10 mm;
 * `camera` more properties (where the camera is). */
std::string
held_out_source (const std::string & motion_path, int seed, const std::string & camera)
{
  return "mocapsrc motion=\"" + motion_path + "\" lead-in=1.5 noise=3 jitter=10 seed=" +
      std::to_string (seed) + " background=scene" + (camera.empty () ? "" : " " + camera);
}

/* The held-out pipeline of one clip with one seed of mocapsrc's noise and jitter. */
Eval
run_held_out (const std::string & clip, int seed, const std::string & tree)
{
  const std::string path = data ("motions/cmu/" + clip + ".bvh");
  /* 01_01 (hops) and 12_03 (a walk) travel 3.5 m towards the camera: started 6 m away,
   * the person stays whole in view (from the default 4 m they walk out of the picture) */
  const bool travels = clip == "01_01" || clip == "12_03";
  return run_eval (tracking_pipeline (held_out_source (path, seed,
              travels ? "camera-distance=6000" : ""), "nwxor", "dm2", tree));
}

constexpr int kHeldOutSeed = 7;

int
accuracy (const std::vector<std::string> &clips, const std::string & tree, int seeds)
{
  std::printf ("Held-out clips over the bundled street, sensor noise 3, clothing jitter 10 mm\n");
  std::printf ("%-12s %7s %7s %6s %10s %10s %7s %9s\n", "clip", "frames", "tracked", "lost",
      "err2d px", "mpjpe mm", "pck", "verdict");
  mocap_bench::CsvTable table;
  table.columns = {"clip", "frames", "tracked", "lost", "err2d_px", "mpjpe_mm", "pck",
    "verdict"};
  double s2 = 0, s3 = 0, sp = 0;
  int n = 0;
  std::map<std::string, std::vector<Eval>> runs;
  for (const std::string & clip : clips) {
    const Eval e = run_held_out (clip, kHeldOutSeed, tree);
    runs[clip].push_back (e);
    if (!e.ok) {
      std::fprintf (stderr, "%s: %s\n", clip.c_str (), e.error.c_str ());
      return 1;
    }
    std::printf ("%-12s %7u %7u %6u %10.2f %10.1f %7.3f %9s\n", clip.c_str (), e.frames,
        e.estimated, e.lost, e.err2d, e.mpjpe, e.pck, e.verdict.c_str ());
    std::fflush (stdout);
    s2 += e.err2d, s3 += e.mpjpe, sp += e.pck, ++n;
    table.rows.push_back ({clip, std::to_string (e.frames), std::to_string (e.estimated),
        std::to_string (e.lost), mocap_bench::csv_number (e.err2d, 2),
        mocap_bench::csv_number (e.mpjpe, 1), mocap_bench::csv_number (e.pck, 3), e.verdict});
  }
  if (n)
    std::printf ("%-12s %7s %7s %6s %10.2f %10.1f %7.3f\n", "mean", "", "", "", s2 / n, s3 / n,
        sp / n);
  /* where the 3D error is: each joint's (poseeval's joint-mpjpe-mm), the roots aligned */
  const std::vector<Eval> &first = runs[clips.front ()];
  if (n && !first.front ().joints.empty ()) {
    std::printf ("\n3D error of each joint, mm (the roots aligned)\n%-18s", "joint");
    for (const std::string & clip : clips)
      std::printf (" %9s", clip.c_str ());
    std::printf ("\n");
    for (size_t j = 0; j < first.front ().joints.size (); j++) {
      std::printf ("%-18s", first.front ().joints[j].c_str ());
      for (const std::string & clip : clips) {
        const Eval & e = runs[clip].front ();
        std::printf (" %9.0f", j < e.joint_mpjpe.size ()? e.joint_mpjpe[j] : 0.0);
      }
      std::printf ("\n");
    }
  }
  if (seeds > 1) {
    std::printf ("\nThe same clips with mocapsrc seeds %d to %d (its noise and jitter differ)\n",
        kHeldOutSeed, kHeldOutSeed + seeds - 1);
    std::printf ("%-12s %6s %10s %16s %10s %8s\n", "clip", "runs", "err2d px", "min - max px",
        "mpjpe mm", "lost");
    double mean_of_means = 0;
    for (const std::string & clip : clips) {
      std::vector<Eval> &r = runs[clip];
      for (int seed = kHeldOutSeed + 1; seed < kHeldOutSeed + seeds; seed++) {
        r.push_back (run_held_out (clip, seed, tree));
        if (!r.back ().ok) {
          std::fprintf (stderr, "%s seed %d: %s\n", clip.c_str (), seed,
              r.back ().error.c_str ());
          return 1;
        }
      }
      double e2 = 0, e3 = 0, lo = 1e9, hi = 0;
      unsigned lost = 0;
      for (const Eval & e : r) {
        e2 += e.err2d, e3 += e.mpjpe, lost += e.lost;
        lo = std::min (lo, e.err2d), hi = std::max (hi, e.err2d);
      }
      mean_of_means += e2 / r.size ();
      std::printf ("%-12s %6zu %10.2f %7.2f - %6.2f %10.1f %8u\n", clip.c_str (), r.size (),
          e2 / r.size (), lo, hi, e3 / r.size (), lost);
      std::fflush (stdout);
    }
    std::printf ("%-12s %6s %10.2f\n", "mean", "", mean_of_means / clips.size ());
  }
  return save_csv ("accuracy", "accuracy: held-out clips over the bundled street, noise 3, "
      "jitter 10 mm; nwxor + dm2", table) ? 0 : 1;
}

/* The person at the frame's edges: clips in which the frame cuts the person off, at the bottom
 * (coming close to the camera) or at a side (stepping out of the picture). */
int
edges (const std::string & tree)
{
  struct Case {
    const char *name, *motion, *camera;
  };
  const Case cases[] = {
    {"walk towards it, from 6 m", "motions/cmu/12_03.bvh", "camera-distance=6000"},
    {"walk towards it, from 5 m", "motions/cmu/12_03.bvh", "camera-distance=5000"},
    {"sidestep, 1.5 m aside", "motions/moves/sidestep-left.bvh", "camera-lateral=1500"},
    {"sidestep, 1.8 m aside", "motions/moves/sidestep-left.bvh", "camera-lateral=1800"},
  };
  std::printf ("The person at the frame's edges (mocapsrc noise 3, jitter 10 mm, seed 7; nwxor + dm2)\n");
  std::printf ("%-26s %7s %7s %10s %10s %9s\n", "case", "frames", "posed", "err2d px", "mpjpe mm",
      "verdict");
  for (const Case & c : cases) {
    const Eval e = run_eval (tracking_pipeline (held_out_source (data (c.motion), kHeldOutSeed,
                c.camera), "nwxor", "dm2", tree));
    if (!e.ok) {
      std::fprintf (stderr, "%s: %s\n", c.name, e.error.c_str ());
      return 1;
    }
    std::printf ("%-26s %7u %7u %10.2f %10.1f %9s\n", c.name, e.frames, e.estimated, e.err2d,
        e.mpjpe, e.verdict.c_str ());
    std::fflush (stdout);
  }
  return 0;
}

struct Timing {
  std::vector<double> ms;
  std::chrono::steady_clock::time_point start;
};

GstPadProbeReturn
on_enter (GstPad *, GstPadProbeInfo *, gpointer data)
{
  ((Timing *) data)->start = std::chrono::steady_clock::now ();
  return GST_PAD_PROBE_OK;
}

GstPadProbeReturn
on_leave (GstPad *, GstPadProbeInfo *, gpointer data)
{
  Timing *t = (Timing *) data;
  t->ms.push_back (std::chrono::duration<double, std::milli> (std::chrono::steady_clock::now () -
          t->start).count ());
  return GST_PAD_PROBE_OK;
}

/* Lets the calling thread run on every processor: the speed mode pins the process to one, and a
 * streaming thread may be an earlier pipeline's, pinned with it. */
void
use_every_core ()
{
  cpu_set_t set;
  CPU_ZERO (&set);
  for (long c = 0; c < sysconf (_SC_NPROCESSORS_ONLN) && c < CPU_SETSIZE; c++)
    CPU_SET (c, &set);
  sched_setaffinity (0, sizeof set, &set);
}

GstPadProbeReturn
on_enter_unpinned (GstPad * pad, GstPadProbeInfo * info, gpointer data)
{
  thread_local bool unpinned = false;
  if (!unpinned) {
    use_every_core ();
    unpinned = true;
  }
  return on_enter (pad, info, data);
}

std::pair<double, double>
median_p95 (std::vector<double> v, size_t skip)
{
  if (v.size () <= skip)
    return {0, 0};
  v.erase (v.begin (), v.begin () + skip);
  std::sort (v.begin (), v.end ());
  return {v[v.size () / 2], v[std::min (v.size () - 1, (size_t) (v.size () * 0.95))]};
}

/* Renders `frames` frames of mocapsrc into memory (so that rendering is not timed). */
std::vector<GstSample *>
render_frames (const std::string & source, int width, int height, int frames)
{
  char desc[1024];
  std::snprintf (desc, sizeof desc, "%s num-buffers=%d ! video/x-raw,format=RGBx,width=%d,"
      "height=%d,framerate=30/1 ! appsink name=sink sync=false", source.c_str (), frames, width,
      height);
  GstElement *pipeline = gst_parse_launch (desc, NULL);
  GstElement *sink = gst_bin_get_by_name (GST_BIN (pipeline), "sink");
  gst_element_set_state (pipeline, GST_STATE_PLAYING);
  std::vector<GstSample *> out;
  GstSample *s;
  while ((s = gst_app_sink_pull_sample (GST_APP_SINK (sink))))
    out.push_back (s);
  gst_element_set_state (pipeline, GST_STATE_NULL);
  gst_object_unref (sink);
  gst_object_unref (pipeline);
  return out;
}

/* Pushes `frames` through "appsrc ! chain ! fakesink", timing the named elements; returns the
 * wall-clock seconds. With `every_core` the pipeline's threads may run on every processor (the
 * caller's affinity is left so). */
double
time_chain (const std::vector<GstSample *> &frames, const std::string & chain,
    const std::vector<std::string> &timed, std::map<std::string, Timing> &timings,
    bool every_core = false)
{
  if (every_core)
    use_every_core ();
  const std::string desc = "appsrc name=src format=time ! " + chain + " ! fakesink sync=false";
  GstElement *pipeline = gst_parse_launch (desc.c_str (), NULL);
  GstElement *src = gst_bin_get_by_name (GST_BIN (pipeline), "src");
  std::vector<GstPad *> pads;
  for (const std::string & name : timed) {
    GstElement *e = gst_bin_get_by_name (GST_BIN (pipeline), name.c_str ());
    GstPad *sinkpad = gst_element_get_static_pad (e, "sink");
    GstPad *srcpad = gst_element_get_static_pad (e, "src");
    gst_pad_add_probe (sinkpad, GST_PAD_PROBE_TYPE_BUFFER, every_core ? on_enter_unpinned :
        on_enter, &timings[name], NULL);
    gst_pad_add_probe (srcpad, GST_PAD_PROBE_TYPE_BUFFER, on_leave, &timings[name], NULL);
    pads.push_back (sinkpad);
    pads.push_back (srcpad);
    gst_object_unref (e);
  }
  g_object_set (src, "caps", gst_sample_get_caps (frames[0]), "block", TRUE, "max-buffers",
      (guint64) 8, NULL);
  /* copies made before the clock starts, so that copying is not timed */
  std::vector<GstBuffer *> copies;
  for (size_t i = 0; i < frames.size (); i++) {
    GstBuffer *copy = gst_buffer_copy_deep (gst_sample_get_buffer (frames[i]));
    GST_BUFFER_PTS (copy) = gst_util_uint64_scale (i, GST_SECOND, 30);
    GST_BUFFER_DURATION (copy) = GST_SECOND / 30;
    copies.push_back (copy);
  }
  gst_element_set_state (pipeline, GST_STATE_PLAYING);
  const auto start = std::chrono::steady_clock::now ();
  for (GstBuffer *b : copies)
    gst_app_src_push_buffer (GST_APP_SRC (src), b);
  gst_app_src_end_of_stream (GST_APP_SRC (src));
  GstBus *bus = gst_element_get_bus (pipeline);
  GstMessage *msg = gst_bus_timed_pop_filtered (bus, GST_CLOCK_TIME_NONE,
      (GstMessageType) (GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  const double seconds = std::chrono::duration<double> (std::chrono::steady_clock::now () -
      start).count ();
  if (GST_MESSAGE_TYPE (msg) == GST_MESSAGE_ERROR) {
    GError *err = NULL;
    gst_message_parse_error (msg, &err, NULL);
    std::fprintf (stderr, "%s: %s\n", chain.c_str (), err->message);
    g_error_free (err);
  }
  gst_message_unref (msg);
  gst_object_unref (bus);
  gst_element_set_state (pipeline, GST_STATE_NULL);
  for (GstPad *p : pads)
    gst_object_unref (p);
  gst_object_unref (src);
  gst_object_unref (pipeline);
  return seconds;
}

/* The number of poses in a tree file, from `mocap-tree info`; 0 when it cannot tell. */
unsigned
tree_poses (const std::string & path)
{
  const std::string cmd = std::string (MOCAP_TREE_PROGRAM) + " info \"" + path + "\" 2>/dev/null";
  FILE *pipe = popen (cmd.c_str (), "r");
  if (!pipe)
    return 0;
  unsigned poses = 0;
  char line[512];
  while (std::fgets (line, sizeof line, pipe))
    if (std::sscanf (line, "poses %u", &poses) == 1)
      break;
  pclose (pipe);
  return poses;
}

std::string
build_tree (int poses)
{
  const std::string path = std::string (g_get_tmp_dir ()) + "/bench-tracking-" +
      std::to_string (poses) + ".mtree";
  if (g_file_test (path.c_str (), G_FILE_TEST_EXISTS))
    return path;
  std::printf ("building a %d-pose tree into %s ...\n", poses, path.c_str ());
  std::fflush (stdout);
  const std::string cmd = std::string (MOCAP_TREE_PROGRAM) + " build --quiet --poses " +
      std::to_string (poses) + " --output \"" + path + "\"";
  if (std::system (cmd.c_str ()) != 0) {
    std::fprintf (stderr, "%s failed\n", cmd.c_str ());
    std::exit (1);
  }
  return path;
}

int
speed (const std::string & tree, const std::vector<int> &sizes, int frames)
{
  /* one core: the streaming threads and llvmpipe share it */
  cpu_set_t set;
  CPU_ZERO (&set);
  CPU_SET (0, &set);
  sched_setaffinity (0, sizeof set, &set);

  const std::string source = "mocapsrc lead-in=1 noise=3 seed=3 background=scene camera-distance=6000 motion=\"" +
      data ("motions/cmu/01_01.bvh") + "\"";
  std::printf ("treefilter ms/frame on one core (320x240 working resolution; %d frames of the "
      "held-out clip 01_01, the first 40 not timed)\n", frames);
  std::printf ("%-34s %8s %10s %8s %8s\n", "tree", "nodes", "median ms", "p95 ms", "frames");
  const std::vector<GstSample *> small = render_frames (source, 320, 240, frames);
  std::vector<std::pair<std::string, std::string>> trees;
  for (int n : sizes)
    trees.push_back ({std::to_string (n) + " poses", build_tree (n)});
  trees.push_back ({"default", tree});
  mocap_bench::CsvTable tree_table;
  tree_table.columns = {"tree", "poses", "median_ms", "p95_ms", "frames"};
  for (const auto & [label, path] : trees) {
    std::map<std::string, Timing> t;
    time_chain (small, "bgsubtract learn-frames=30" + extra (bgsubtract_extra) +
        " ! silpyramid ! treefilter name=tf post-messages=false" + tree_property (path) +
        extra (treefilter_extra), {"tf"}, t);
    const auto [median, p95] = median_p95 (t["tf"].ms, 40);
    std::printf ("%-34s %8s %10.3f %8.3f %8zu\n", label.c_str (), "", median, p95,
        t["tf"].ms.size ());
    std::fflush (stdout);
    if (!csv_dir.empty ())
      tree_table.rows.push_back ({label, std::to_string (tree_poses (path.empty ()?
                      data ("trees/A5.mtree") : path)), mocap_bench::csv_number (median),
          mocap_bench::csv_number (p95), std::to_string (t["tf"].ms.size ())});
  }

  std::printf ("\nThe whole chain at 640x480 (one core): ms/frame of each element\n");
  const std::vector<GstSample *> big = render_frames (source, 640, 480, frames);
  std::map<std::string, Timing> t;
  const double seconds = time_chain (big, "bgsubtract name=bg learn-frames=30" +
      extra (bgsubtract_extra) + " ! silpyramid name=sp ! treefilter name=tf "
      "post-messages=false" + tree_property (tree) + extra (treefilter_extra), {"bg", "sp", "tf"},
      t);
  double total = 0;
  mocap_bench::CsvTable chain_table;
  chain_table.columns = {"element", "median_ms", "p95_ms"};
  const std::pair<const char *, const char *> elements[] = {
    {"bg", "bgsubtract"}, {"sp", "silpyramid"}, {"tf", "treefilter"},
  };
  for (const auto & [name, element] : elements) {
    const auto [median, p95] = median_p95 (t[name].ms, 40);
    total += median;
    std::printf ("%-12s median %.3f ms, p95 %.3f ms\n", name, median, p95);
    chain_table.rows.push_back ({element, mocap_bench::csv_number (median),
        mocap_bench::csv_number (p95)});
  }
  std::printf ("sum of medians %.3f ms: %.0f frames/s; wall clock %.0f frames/s over %zu "
      "frames\n", total, 1000.0 / total, big.size () / seconds, big.size ());
  const std::string clip = std::to_string (frames) + " frames of 01_01, the first 40 not timed";
  chain_table.comments.push_back ("wall clock " + mocap_bench::csv_number (big.size () /
          seconds, 0) + " frames/s");

  /* Last (its threads are no longer pinned): the chain as a user on this machine runs it, a
   * queue before treefilter so that it has a core of its own. */
  const long cores = sysconf (_SC_NPROCESSORS_ONLN);
  std::printf ("\nThe whole chain at 640x480 on %ld cores, a queue before treefilter "
      "(bgsubtract and silpyramid in one thread, treefilter in the queue's)\n", cores);
  std::map<std::string, Timing> t2;
  const double seconds2 = time_chain (big, "bgsubtract name=bg learn-frames=30" +
      extra (bgsubtract_extra) + " ! silpyramid name=sp ! queue max-size-buffers=4 ! "
      "treefilter name=tf post-messages=false" + tree_property (tree) + extra (treefilter_extra),
      {"bg", "sp", "tf"}, t2, true);
  for (const auto & [name, element] : elements) {
    const auto [median, p95] = median_p95 (t2[name].ms, 40);
    std::printf ("%-12s median %.3f ms, p95 %.3f ms\n", name, median, p95);
  }
  std::printf ("wall clock %.0f frames/s over %zu frames\n", big.size () / seconds2, big.size ());
  chain_table.comments.push_back ("on " + std::to_string (cores) + " cores, a queue before "
      "treefilter: wall clock " + mocap_bench::csv_number (big.size () / seconds2, 0) +
      " frames/s");
  const bool saved = save_csv ("speed-trees", "speed: treefilter at 320x240 on one core, " +
      clip, tree_table) && save_csv ("speed-chain", "speed: the chain at 640x480 on one core, " +
      clip, chain_table);
  for (GstSample *s : small)
    gst_sample_unref (s);
  for (GstSample *s : big)
    gst_sample_unref (s);
  return saved ? 0 : 1;
}

}  // namespace

int
main (int argc, char **argv)
{
  mocap_bench::use_build_tree_plugin ();
  gst_init (&argc, &argv);
  mocap_bench::require_elements ("mocapsrc", "bgsubtract", "silpyramid", "treefilter",
      "poseeval", NULL);
  const gchar *env = g_getenv ("MOCAP_DATA_DIR");
  data_dir = env ? env : MOCAP_SOURCE_DATA_DIR;
  g_setenv ("LP_NUM_THREADS", "0", FALSE);      /* llvmpipe on the calling thread */
  if (argc < 2) {
    std::fprintf (stderr, "usage: %s figure4|accuracy|edges|speed [--tree FILE] [--csv DIR] "
        "[--treefilter \"PROP=VALUE ...\"] [--bgsubtract \"PROP=VALUE ...\"] [--only CONFIG] [--verbose] "
        "[--seeds N]\n", argv[0]);
    return 2;
  }
  const std::string mode = argv[1];
  std::string tree, clip = data ("motions/moves/swing-right-arm.bvh");
  bool verbose = false;
  std::string only;
  std::vector<int> sizes = {5000, 20000};
  int frames = 240, seeds = 1;
  std::vector<std::string> clips;
  for (int i = 2; i < argc; i++) {
    const std::string a = argv[i];
    if (a == "--tree" && i + 1 < argc)
      tree = argv[++i];
    else if (a == "--treefilter" && i + 1 < argc)
      treefilter_extra = argv[++i];
    else if (a == "--bgsubtract" && i + 1 < argc)
      bgsubtract_extra = argv[++i];
    else if (a == "--clip" && i + 1 < argc)
      clip = argv[++i];
    else if (a == "--verbose")
      verbose = true;
    else if (a == "--only" && i + 1 < argc)
      only = argv[++i];
    else if (a == "--frames" && i + 1 < argc)
      frames = std::atoi (argv[++i]);
    else if (a == "--seeds" && i + 1 < argc)
      seeds = std::max (1, std::atoi (argv[++i]));
    else if (a == "--csv" && i + 1 < argc)
      csv_dir = argv[++i];
    else if (a == "--sizes" && i + 1 < argc) {
      sizes.clear ();
      std::stringstream ss (argv[++i]);
      std::string item;
      while (std::getline (ss, item, ','))
        if (!item.empty ())
          sizes.push_back (std::atoi (item.c_str ()));
    } else if (a.rfind ("--", 0) != 0)
      clips.push_back (a);
    else {
      std::fprintf (stderr, "unknown option %s\n", a.c_str ());
      return 2;
    }
  }
  std::printf ("machine: %u cores; %s\n\n", g_get_num_processors (), gst_version_string ());
  if (mode == "figure4")
    return figure4 (clip, tree, verbose, only);
  if (mode == "accuracy")
    return accuracy (clips.empty ()? std::vector<std::string> {"01_01", "cmuGolf", "12_03",
        "13_42"} : clips, tree, seeds);
  if (mode == "edges")
    return edges (tree);
  if (mode == "speed") {
    if (frames <= 40) {
      std::fprintf (stderr, "--frames must be more than the 40 frames not timed\n");
      return 2;
    }
    return speed (tree, sizes, frames);
  }
  std::fprintf (stderr, "unknown mode %s\n", mode.c_str ());
  return 2;
}
