/* Benchmark of the foundation stages: ms/frame of bgsubtract and silpyramid on 640x480 frames of
 * the bundled real video, and, in the same run on the same frames, of the stock `segmentation`
 * element (gst-plugins-bad's OpenCV MOG2) as the baseline.
 *
 *   bench-foundation [--frames N] [--single-thread] [--video PATH] [--csv DIR]
 *
 * Each element is timed per frame between a probe on its sink pad and one on its src pad (the
 * elements transform in place in the streaming thread, so that is exactly its processing), over
 * the frames after warm-up (bgsubtract's learning frames). Frames are decoded beforehand and
 * pushed from memory, one writable copy each, so decoding and copies are not timed.
 *
 * With --csv DIR the table also goes to DIR/foundation.csv (DIR/foundation-single-thread.csv
 * with --single-thread; tests/bench/csv.h), which tests/bench/plot-benchmarks draws.
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include <gst/app/gstappsink.h>
#include <gst/app/gstappsrc.h>
#include <gst/gst.h>

#include "csv.h"
#include "plugin.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

namespace {

constexpr int kWidth = 640, kHeight = 480;
constexpr guint kLearnFrames = 30;

struct Timing {
  std::vector<double> ms;       /* per frame */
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

std::vector<GstSample *>
decode_frames (const std::string & video, guint n)
{
  gchar *desc = g_strdup_printf ("filesrc location=\"%s\" ! decodebin ! videoconvert ! "
      "videoscale ! video/x-raw,format=RGBA,width=%d,height=%d ! appsink name=sink sync=false",
      video.c_str (), kWidth, kHeight);
  GError *error = NULL;
  GstElement *pipeline = gst_parse_launch (desc, &error);
  g_free (desc);
  if (!pipeline) {
    g_printerr ("cannot decode %s: %s\n", video.c_str (), error->message);
    exit (1);
  }
  GstElement *sink = gst_bin_get_by_name (GST_BIN (pipeline), "sink");
  gst_element_set_state (pipeline, GST_STATE_PLAYING);
  std::vector<GstSample *> frames;
  while (frames.size () < n) {
    GstSample *sample = gst_app_sink_pull_sample (GST_APP_SINK (sink));
    if (!sample)
      break;
    frames.push_back (sample);
  }
  gst_element_set_state (pipeline, GST_STATE_NULL);
  gst_object_unref (sink);
  gst_object_unref (pipeline);
  if (frames.empty ()) {
    g_printerr ("no frames decoded from %s (is gstreamer1.0-libav installed?)\n",
        video.c_str ());
    exit (1);
  }
  return frames;
}

/* Pushes the frames through "appsrc ! <chain> ! fakesink" and times the element named
 * `timed`. Returns an empty vector if the chain cannot be built. */
std::vector<double>
run (const std::vector<GstSample *> &frames, const std::string & chain, const char *timed)
{
  const std::string desc = "appsrc name=src format=time ! " + chain + " ! fakesink sync=false";
  GError *error = NULL;
  GstElement *pipeline = gst_parse_launch (desc.c_str (), &error);
  if (!pipeline) {
    g_clear_error (&error);
    return {};
  }
  GstElement *src = gst_bin_get_by_name (GST_BIN (pipeline), "src");
  GstElement *element = gst_bin_get_by_name (GST_BIN (pipeline), timed);
  Timing timing;
  GstPad *sinkpad = gst_element_get_static_pad (element, "sink");
  GstPad *srcpad = gst_element_get_static_pad (element, "src");
  gst_pad_add_probe (sinkpad, GST_PAD_PROBE_TYPE_BUFFER, on_enter, &timing, NULL);
  gst_pad_add_probe (srcpad, GST_PAD_PROBE_TYPE_BUFFER, on_leave, &timing, NULL);
  g_object_set (src, "caps", gst_sample_get_caps (frames[0]), "block", TRUE,
      "max-buffers", (guint64) 4, NULL);

  gst_element_set_state (pipeline, GST_STATE_PLAYING);
  for (size_t i = 0; i < frames.size (); i++) {
    GstBuffer *copy = gst_buffer_copy_deep (gst_sample_get_buffer (frames[i]));
    GST_BUFFER_PTS (copy) = gst_util_uint64_scale (i, GST_SECOND, 10);
    GST_BUFFER_DURATION (copy) = GST_SECOND / 10;
    gst_app_src_push_buffer (GST_APP_SRC (src), copy);
  }
  gst_app_src_end_of_stream (GST_APP_SRC (src));
  GstBus *bus = gst_element_get_bus (pipeline);
  GstMessage *msg = gst_bus_timed_pop_filtered (bus, GST_CLOCK_TIME_NONE,
      (GstMessageType) (GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  const bool ok = GST_MESSAGE_TYPE (msg) == GST_MESSAGE_EOS;
  if (!ok) {
    GError *err = NULL;
    gst_message_parse_error (msg, &err, NULL);
    g_printerr ("%s: %s\n", chain.c_str (), err->message);
    g_error_free (err);
  }
  gst_message_unref (msg);
  gst_object_unref (bus);
  gst_element_set_state (pipeline, GST_STATE_NULL);
  gst_object_unref (sinkpad);
  gst_object_unref (srcpad);
  gst_object_unref (element);
  gst_object_unref (src);
  gst_object_unref (pipeline);
  if (!ok)
    return {};
  /* steady state only: drop the learning frames */
  if (timing.ms.size () > kLearnFrames + 10)
    timing.ms.erase (timing.ms.begin (), timing.ms.begin () + kLearnFrames);
  return timing.ms;
}

struct Summary {
  double median = 0, mean = 0, p95 = 0;
};

Summary
summarise (std::vector<double> v)
{
  Summary s;
  if (v.empty ())
    return s;
  std::sort (v.begin (), v.end ());
  s.median = v[v.size () / 2];
  s.p95 = v[std::min (v.size () - 1, (size_t) (v.size () * 0.95))];
  for (double x : v)
    s.mean += x;
  s.mean /= v.size ();
  return s;
}

std::string
cpu_model ()
{
  std::ifstream cpuinfo ("/proc/cpuinfo");
  std::string line;
  while (std::getline (cpuinfo, line))
    if (line.rfind ("model name", 0) == 0)
      return line.substr (line.find (':') + 2);
  return "unknown CPU";
}

}  // namespace

int
main (int argc, char **argv)
{
  guint n_frames = 200;
  gboolean single_thread = FALSE;
  gchar *video = NULL;
  gchar *csv_dir = NULL;
  GOptionEntry entries[] = {
    {"frames", 0, 0, G_OPTION_ARG_INT, &n_frames, "Frames to time (default 200)", "N"},
    {"single-thread", 0, 0, G_OPTION_ARG_NONE, &single_thread,
        "Keep OpenCV to one thread (all elements)", NULL},
    {"video", 0, 0, G_OPTION_ARG_FILENAME, &video,
        "Video to decode (default: the bundled vtest_part0.avi)", "PATH"},
    {"csv", 0, 0, G_OPTION_ARG_FILENAME, &csv_dir,
        "Also write the table to DIR/foundation[-single-thread].csv", "DIR"},
    {NULL}
  };
  mocap_bench::use_build_tree_plugin ();
  GOptionContext *ctx = g_option_context_new ("- time bgsubtract, silpyramid and segmentation");
  g_option_context_add_main_entries (ctx, entries, NULL);
  g_option_context_add_group (ctx, gst_init_get_option_group ());
  GError *error = NULL;
  if (!g_option_context_parse (ctx, &argc, &argv, &error)) {
    g_printerr ("%s\n", error->message);
    return 2;
  }
  g_option_context_free (ctx);
  if (n_frames == 0 || n_frames > 100000) {
    g_printerr ("--frames must be between 1 and 100000\n");
    return 2;
  }
  if (single_thread)
    cv::setNumThreads (0);

  std::string path = video ? video : "";
  if (path.empty ()) {
    const gchar *dir = g_getenv ("MOCAP_DATA_DIR");
    path = std::string (dir ? dir : MOCAP_SOURCE_DATA_DIR) + "/scenes/vtest/vtest_part0.avi";
  }
  const std::vector<GstSample *> frames = decode_frames (path, n_frames + kLearnFrames);

  g_print ("bench-foundation: %zu frames of %s at %dx%d RGBA (first %u not timed)\n",
      frames.size (), path.c_str (), kWidth, kHeight, kLearnFrames);
  g_print ("machine: %s, %u cores; GStreamer %s; OpenCV %s; OpenCV threads: %s\n\n",
      cpu_model ().c_str (), g_get_num_processors (), gst_version_string (), CV_VERSION,
      single_thread ? "1" : "default");

  struct Row {
    const char *label, *chain, *timed;
  };
  const Row rows[] = {
    {"bgsubtract (RGBA in)", "bgsubtract name=e", "e"},
    {"bgsubtract (I420 in)",
        "videoconvert ! video/x-raw,format=I420 ! bgsubtract name=e", "e"},
    {"silpyramid (after bgsubtract)", "bgsubtract ! silpyramid name=e", "e"},
    {"segmentation method=mog2 (baseline)", "segmentation name=e method=mog2", "e"},
    /* what the texture test costs: bgsubtract by colour alone */
    {"bgsubtract texture-threshold=0", "bgsubtract name=e texture-threshold=0", "e"},
  };
  g_print ("%-38s %10s %10s %10s %8s\n", "element", "median ms", "mean ms", "p95 ms", "frames");
  double bg_median = 0, seg_median = 0;
  mocap_bench::CsvTable table;
  table.columns = {"element", "median_ms", "mean_ms", "p95_ms", "frames"};
  for (const Row & row : rows) {
    const std::vector<double> ms = run (frames, row.chain, row.timed);
    if (ms.empty ()) {
      g_print ("%-38s %10s   (not available: apt install gstreamer1.0-opencv)\n", row.label,
          "-");
      continue;
    }
    const Summary s = summarise (ms);
    g_print ("%-38s %10.3f %10.3f %10.3f %8zu\n", row.label, s.median, s.mean, s.p95,
        ms.size ());
    table.rows.push_back ({row.label, mocap_bench::csv_number (s.median),
        mocap_bench::csv_number (s.mean), mocap_bench::csv_number (s.p95),
        std::to_string (ms.size ())});
    if (row.label == rows[0].label)
      bg_median = s.median;
    if (row.label == rows[3].label)
      seg_median = s.median;
  }
  if (bg_median > 0 && seg_median > 0)
    g_print ("\nbgsubtract is %.1fx faster than segmentation (median, same frames, same run); "
        "target >= 3x\n", seg_median / bg_median);
  bool saved = true;
  if (csv_dir) {
    gchar *name = g_path_get_basename (path.c_str ());
    table.comments = {"bench-foundation: " + std::to_string (frames.size ()) + " frames of " +
          name + " at 640x480 RGBA (the first " + std::to_string (kLearnFrames) +
          " not timed), OpenCV threads: " +
          (single_thread ? "1" : "default"), "measured " + mocap_bench::csv_today () + " on " +
          cpu_model () + ", " + std::to_string (g_get_num_processors ()) + " cores; " +
          gst_version_string () + "; OpenCV " + CV_VERSION};
    g_free (name);
    saved = mocap_bench::write_csv (csv_dir, single_thread ? "foundation-single-thread" :
        "foundation", table);
  }
  for (GstSample *s : frames)
    gst_sample_unref (s);
  g_free (video);
  g_free (csv_dir);
  return saved ? 0 : 1;
}
