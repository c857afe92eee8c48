/* gst-mocap example: an application that reads the pose meta from the buffers of a pipeline.
 *
 *   mocap-print-poses [PIPELINE]
 *
 * Runs PIPELINE (gst-launch-1.0 syntax, ending in an appsink called "sink"), by default
 *
 *   mocapsrc num-buffers=3 ! video/x-raw,width=320,height=240 ! appsink name=sink
 *
 * and prints, for every frame, its time, the pose's tracking state, confidence and body, then
 * every joint: its 3D position (mm, camera frame: x right, y down, z forward), its 2D position
 * (pixels of the frame) and whether it is visible. A buffer may carry two poses, treefilter's
 * estimate ("... ! silpyramid ! treefilter ! appsink name=sink") and the ground truth that
 * mocapsrc attaches: both are printed, the estimate first.
 *
 * Build it against an installed gst-mocap:
 *
 *   c++ print-poses.cpp -o mocap-print-poses \
 *       $(pkg-config --cflags --libs gstreamer-mocap-1.0 gstreamer-app-1.0)
 *
 * Exit status: 0 when at least one frame had a pose, 1 otherwise (or on a pipeline error).
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include <gst/app/gstappsink.h>
#include <gst/gst.h>
#include <gst/mocap/mocapmeta.h>

#include <cstdio>
#include <string>

static const char *DEFAULT_PIPELINE =
    "mocapsrc num-buffers=3 ! video/x-raw,width=320,height=240 ! appsink name=sink";

static const char *
state_name (GstMocapTrackingState state)
{
  const char *name = gst_mocap_tracking_state_get_name (state);
  return name ? name : "unknown";
}

static void
print_pose (guint64 frame, GstBuffer * buffer, const GstMocapPoseMeta * pose)
{
  std::printf ("frame %" G_GUINT64_FORMAT "  %" GST_TIME_FORMAT "  %s  %s  confidence %.2f  "
      "body %s  %ux%u\n", frame, GST_TIME_ARGS (GST_BUFFER_PTS (buffer)),
      pose->ground_truth ? "truth" : "estimate", state_name (pose->state), pose->confidence,
      pose->body, pose->frame_width, pose->frame_height);
  if (!gst_mocap_pose_meta_has_pose (pose))
    return;                     /* lost, or no candidate yet: the pose fields hold nothing */
  for (guint j = 0; j < GST_MOCAP_N_JOINTS; j++) {
    const gfloat *p = pose->joints_3d[j], *uv = pose->joints_2d[j];
    std::printf ("  %-17s %8.1f %8.1f %8.1f mm  %7.1f %7.1f px  %s\n",
        gst_mocap_joint_get_name (j), p[0], p[1], p[2], uv[0], uv[1],
        (pose->joint_visible >> j & 1u) ? "visible" : "hidden");
  }
}

int
main (int argc, char **argv)
{
  gst_init (&argc, &argv);
  std::string description;
  for (int i = 1; i < argc; i++)
    description += std::string (i > 1 ? " " : "") + argv[i];
  if (description.empty ())
    description = DEFAULT_PIPELINE;

  GError *error = NULL;
  GstElement *pipeline = gst_parse_launch (description.c_str (), &error);
  if (!pipeline) {
    std::fprintf (stderr, "Bad pipeline: %s\n", error->message);
    g_error_free (error);
    return 1;
  }
  GstElement *sink = gst_bin_get_by_name (GST_BIN (pipeline), "sink");
  if (!sink || !GST_IS_APP_SINK (sink)) {
    std::fprintf (stderr, "The pipeline needs an appsink called \"sink\" at its end.\n");
    return 1;
  }
  g_object_set (sink, "sync", FALSE, NULL);

  GstBus *bus = gst_element_get_bus (pipeline);
  gst_element_set_state (pipeline, GST_STATE_PLAYING);
  guint64 frames = 0, with_pose = 0;
  GstMessage *failure = NULL;
  while (!failure) {
    GstSample *sample = gst_app_sink_try_pull_sample (GST_APP_SINK (sink), GST_SECOND / 10);
    if (sample) {
      GstBuffer *buffer = gst_sample_get_buffer (sample);
      const GstMocapPoseMeta *estimate = gst_buffer_get_mocap_pose_meta (buffer, FALSE);
      const GstMocapPoseMeta *truth = gst_buffer_get_mocap_pose_meta (buffer, TRUE);
      for (const GstMocapPoseMeta * pose : {estimate, truth})
        if (pose)
          print_pose (frames, buffer, pose);
      if (estimate || truth)
        with_pose++;
      else
        std::printf ("frame %" G_GUINT64_FORMAT "  %" GST_TIME_FORMAT "  no pose\n", frames,
            GST_TIME_ARGS (GST_BUFFER_PTS (buffer)));
      frames++;
      gst_sample_unref (sample);
    } else if (gst_app_sink_is_eos (GST_APP_SINK (sink))) {
      break;
    }
    failure = gst_bus_pop_filtered (bus, GST_MESSAGE_ERROR);
  }
  if (failure) {
    GError *err = NULL;
    gchar *debug = NULL;
    gst_message_parse_error (failure, &err, &debug);
    std::fprintf (stderr, "Error from %s: %s\n%s\n", GST_OBJECT_NAME (failure->src),
        err->message, debug ? debug : "");
    g_error_free (err);
    g_free (debug);
    gst_message_unref (failure);
  }
  gst_element_set_state (pipeline, GST_STATE_NULL);
  gst_object_unref (bus);
  gst_object_unref (sink);
  gst_object_unref (pipeline);
  std::printf ("%" G_GUINT64_FORMAT " frames, %" G_GUINT64_FORMAT " with a pose\n", frames,
      with_pose);
  return failure || with_pose == 0 ? 1 : 0;
}
