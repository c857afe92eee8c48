/* gst-mocap example: the paper's game in miniature (DESIGN.md §1.8, docs/game.md).
 *
 *   mocap-game [OPTION...] [SOURCE]
 *
 * Embeds the whole chain,
 *
 *   SOURCE ! videoconvert ! bgsubtract ! silpyramid ! treefilter ! gesture ! poseoverlay !
 *     videoconvert ! video/x-raw,format=BGRx ! videobox ! [the game drawn] ! videoconvert !
 *     vp8enc ! webmmux ! filesink location=game.webm
 *
 * where SOURCE is mocapsrc performing the game's moves (models/motions/moves/all-moves.bvh over
 * the bundled street) unless a source is given in gst-launch-1.0 syntax ("v4l2src" for a camera).
 * The moves come from the gesture element's `gesture` bus messages, the avatar's place from the
 * pose meta on the buffers (read through <gst/mocap/mocapmeta.h> alone, as any application
 * would); the game (game.h) turns them into attacks and dodges against an opponent, and the
 * stage (stage.h) is drawn into a band that videobox adds below the camera's picture.
 *
 * Every event is printed with its stream time; at the end, the score and the file written.
 * Exit status: 0 when the stream ran to its end (won, lost or undecided), 1 on any error.
 *
 * The meson build makes it (build/examples/game/mocap-game); against an installed gst-mocap:
 *
 *   c++ -std=c++17 mocap-game.cpp game.cc stage.cc -o mocap-game \
 *       $(pkg-config --cflags --libs gstreamer-mocap-1.0 opencv4)
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include <glib-unix.h>
#include <gst/gst.h>
#include <gst/mocap/mocapmeta.h>
#include <gst/video/video.h>

#include <opencv2/core.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>

#include "game.h"
#include "stage.h"

static const char *STAGE_NAME = "mocapgamestage";

struct App
{
  mocap_game::Game game;
  /* The game is fed by the bus's sync handler and by pad probes: all in the streaming thread
   * today, but a queue in a SOURCE given on the command line would not change that, and the
   * main thread reads it for the summary. */
  std::mutex lock;

  gboolean truth = FALSE;
  guint64 max_frames = 0;       /* 0: until the stream ends */
  GstElement *pipeline = NULL;
  GstElement *stage = NULL;     /* the videobox */
  GMainLoop *loop = NULL;

  /* streaming thread */
  int picture_height = 0;       /* rows of the camera's picture; the stage is below */
  guint64 frames_in = 0;
  guint64 frames_drawn = 0;
  guint64 poses = 0;
  gboolean eos_asked = FALSE;

  int exit_status = 0;
  gboolean interrupted = FALSE;
};

static double
seconds (GstClockTime t)
{
  return (double) t / GST_SECOND;
}

static void
print_events (const std::vector < mocap_game::Event > &events)
{
  for (const mocap_game::Event & e:events)
    std::printf ("%9.3f s  %s\n", e.time, e.describe ().c_str ());
  if (!events.empty ())
    std::fflush (stdout);
}

/* The buffer's stream time, through the segment that came before it on @pad. */
static GstClockTime
stream_time (GstPad * pad, GstBuffer * buffer)
{
  GstClockTime pts = GST_BUFFER_PTS (buffer);
  GstEvent *event = gst_pad_get_sticky_event (pad, GST_EVENT_SEGMENT, 0);
  if (!event || !GST_CLOCK_TIME_IS_VALID (pts)) {
    if (event)
      gst_event_unref (event);
    return pts;
  }
  const GstSegment *segment;
  gst_event_parse_segment (event, &segment);
  GstClockTime t = gst_segment_to_stream_time (segment, GST_FORMAT_TIME, pts);
  gst_event_unref (event);
  return t;
}

/* The gesture messages, in the thread that posts them: before the buffer that completed the move
 * reaches the probes below, so a move and the frame it happened in are handled in that order
 * whatever the main loop is doing. */
static GstBusSyncReply
on_sync_message (GstBus * bus, GstMessage * message, gpointer data)
{
  App *app = (App *) data;
  if (GST_MESSAGE_TYPE (message) != GST_MESSAGE_ELEMENT ||
      !gst_message_has_name (message, "gesture"))
    return GST_BUS_PASS;
  const GstStructure *s = gst_message_get_structure (message);
  const gchar *name = gst_structure_get_string (s, "name");
  guint64 at = GST_CLOCK_TIME_NONE;
  if (!name || !gst_structure_get_uint64 (s, "stream-time", &at) ||
      !GST_CLOCK_TIME_IS_VALID (at)) {
    std::fprintf (stderr, "mocap-game: a gesture message without a name or a stream time\n");
    return GST_BUS_DROP;
  }
  std::lock_guard < std::mutex > hold (app->lock);
  print_events (app->game.move (seconds (at), name));
  return GST_BUS_DROP;
}

/* videobox's sink pad: the picture's size (which sets the stage's height) and, for every frame,
 * where the body is. */
static GstPadProbeReturn
on_picture (GstPad * pad, GstPadProbeInfo * info, gpointer data)
{
  App *app = (App *) data;
  if (info->type & GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM) {
    GstEvent *event = GST_PAD_PROBE_INFO_EVENT (info);
    if (GST_EVENT_TYPE (event) == GST_EVENT_CAPS) {
      GstCaps *caps;
      GstVideoInfo vinfo;
      gst_event_parse_caps (event, &caps);
      if (gst_video_info_from_caps (&vinfo, caps)) {
        /* Before videobox sees the caps, so its output caps already have the band. */
        app->picture_height = GST_VIDEO_INFO_HEIGHT (&vinfo);
        g_object_set (app->stage, "bottom",
            -mocap_game::stageHeight (app->picture_height), NULL);
      }
    }
    return GST_PAD_PROBE_OK;
  }

  GstBuffer *buffer = GST_PAD_PROBE_INFO_BUFFER (info);
  if (app->max_frames && app->frames_in >= app->max_frames) {
    if (!app->eos_asked) {
      /* The main thread sends EOS into the pipeline, from its sources, so every element and the
       * muxer finish properly; the frames until then are not part of the game. */
      app->eos_asked = TRUE;
      gst_element_post_message (app->pipeline,
          gst_message_new_application (GST_OBJECT (app->pipeline),
              gst_structure_new_empty ("mocap-game-enough")));
    }
    return GST_PAD_PROBE_DROP;
  }
  app->frames_in++;

  GstClockTime t = stream_time (pad, buffer);
  if (!GST_CLOCK_TIME_IS_VALID (t))
    return GST_PAD_PROBE_OK;
  const GstMocapPoseMeta *pose = gst_buffer_get_mocap_pose_meta (buffer, app->truth);
  std::lock_guard < std::mutex > hold (app->lock);
  if (pose && pose->state == GST_MOCAP_TRACKING_TRACKING && pose->frame_width > 0) {
    app->poses++;
    print_events (app->game.observeBody (seconds (t),
            pose->joints_2d[GST_MOCAP_JOINT_HIPS][0] / pose->frame_width));
  } else {
    print_events (app->game.advance (seconds (t)));
  }
  return GST_PAD_PROBE_OK;
}

/* videobox's source pad: the stage drawn into the band below the picture. */
static GstPadProbeReturn
on_frame (GstPad * pad, GstPadProbeInfo * info, gpointer data)
{
  App *app = (App *) data;
  GstCaps *caps = gst_pad_get_current_caps (pad);
  GstVideoInfo vinfo;
  gboolean ok = caps && gst_video_info_from_caps (&vinfo, caps);
  if (caps)
    gst_caps_unref (caps);
  if (!ok)
    return GST_PAD_PROBE_OK;

  /* Upstream may still hold the buffer (a tee, a queue's copy): draw on a writable one. */
  GstBuffer *buffer = gst_buffer_make_writable (GST_PAD_PROBE_INFO_BUFFER (info));
  GST_PAD_PROBE_INFO_DATA (info) = buffer;
  GstVideoFrame frame;
  if (!gst_video_frame_map (&frame, &vinfo, buffer, GST_MAP_READWRITE))
    return GST_PAD_PROBE_OK;
  cv::Mat image (GST_VIDEO_FRAME_HEIGHT (&frame), GST_VIDEO_FRAME_WIDTH (&frame), CV_8UC4,
      GST_VIDEO_FRAME_PLANE_DATA (&frame, 0), GST_VIDEO_FRAME_PLANE_STRIDE (&frame, 0));
  {
    std::lock_guard < std::mutex > hold (app->lock);
    mocap_game::drawStage (image, app->picture_height, app->game);
  }
  gst_video_frame_unmap (&frame);
  app->frames_drawn++;
  return GST_PAD_PROBE_OK;
}

static void
print_message (GstMessage * message, const char *what)
{
  GError *err = NULL;
  gchar *debug = NULL;
  if (GST_MESSAGE_TYPE (message) == GST_MESSAGE_ERROR)
    gst_message_parse_error (message, &err, &debug);
  else
    gst_message_parse_warning (message, &err, &debug);
  std::fprintf (stderr, "%s from %s: %s\n%s%s", what, GST_OBJECT_NAME (message->src),
      err->message, debug ? debug : "", debug ? "\n" : "");
  g_error_free (err);
  g_free (debug);
}

static gboolean
on_message (GstBus * bus, GstMessage * message, gpointer data)
{
  App *app = (App *) data;
  switch (GST_MESSAGE_TYPE (message)) {
    case GST_MESSAGE_ERROR:
      print_message (message, "Error");
      app->exit_status = 1;
      g_main_loop_quit (app->loop);
      break;
    case GST_MESSAGE_WARNING:
      print_message (message, "Warning");
      break;
    case GST_MESSAGE_EOS:
      g_main_loop_quit (app->loop);
      break;
    case GST_MESSAGE_APPLICATION:
      if (gst_message_has_name (message, "mocap-game-enough"))
        gst_element_send_event (app->pipeline, gst_event_new_eos ());
      break;
    default:
      break;
  }
  return TRUE;
}

/* Ctrl-C: end the stream properly (the file stays playable); a second one stops at once. */
static gboolean
on_interrupt (gpointer data)
{
  App *app = (App *) data;
  if (app->interrupted) {
    app->exit_status = 1;
    g_main_loop_quit (app->loop);
    return G_SOURCE_REMOVE;
  }
  app->interrupted = TRUE;
  std::fprintf (stderr, "mocap-game: interrupted, ending the stream (Ctrl-C again to stop now)\n");
  gst_element_send_event (app->pipeline, gst_event_new_eos ());
  return G_SOURCE_CONTINUE;
}

/* A property value for gst_parse_launch: double quotes, which it strips (single quotes it keeps). */
static std::string
quoted (const std::string & value)
{
  std::string q = "\"";
  for (char c:value) {
    if (c == '"' || c == '\\')
      q += '\\';
    q += c;
  }
  return q + "\"";
}

static std::string
default_motion (void)
{
  const char *dir = g_getenv ("MOCAP_DATA_DIR");
  std::string data = dir && *dir ? dir : "models";
  return data + "/motions/moves/all-moves.bvh";
}

int
main (int argc, char **argv)
{
  gchar *output = NULL, *motion = NULL, *size = NULL, *tree = NULL;
  gboolean truth = FALSE;
  gint64 frames = 0;
  const GOptionEntry entries[] = {
    {"output", 'o', 0, G_OPTION_ARG_FILENAME, &output,
        "The video to write (WebM, VP8; default game.webm)", "FILE"},
    {"motion", 'm', 0, G_OPTION_ARG_FILENAME, &motion,
          "The BVH mocapsrc performs (default: $MOCAP_DATA_DIR or models/, "
          "motions/moves/all-moves.bvh)", "BVH"},
    {"truth", 't', 0, G_OPTION_ARG_NONE, &truth,
          "Recognise the moves, and place the avatar, from mocapsrc's ground truth instead of "
          "treefilter's estimate", NULL},
    {"frames", 'n', 0, G_OPTION_ARG_INT64, &frames, "Stop after N frames", "N"},
    {"size", 's', 0, G_OPTION_ARG_STRING, &size,
        "mocapsrc's picture size (default 640x480)", "WxH"},
    {"tree", 0, 0, G_OPTION_ARG_FILENAME, &tree,
        "treefilter's tree (default: the body's tree mocap-tree build made)", "FILE"},
    {NULL}
  };
  GOptionContext *context = g_option_context_new ("[SOURCE] - the paper's game in miniature");
  g_option_context_set_summary (context,
      "SOURCE is a pipeline fragment in gst-launch-1.0 syntax (e.g. \"v4l2src\"); by default\n"
      "mocapsrc performs the game's moves over the bundled street.");
  g_option_context_add_main_entries (context, entries, NULL);
  g_option_context_add_group (context, gst_init_get_option_group ());
  GError *error = NULL;
  if (!g_option_context_parse (context, &argc, &argv, &error)) {
    std::fprintf (stderr, "mocap-game: %s (--help lists the options)\n", error->message);
    return 1;
  }
  g_option_context_free (context);

  std::string source;
  for (int i = 1; i < argc; i++)
    source += std::string (i > 1 ? " " : "") + argv[i];
  int width = 640, height = 480;
  if (size && (std::sscanf (size, "%dx%d", &width, &height) != 2 || width < 16 || height < 16 ||
          width > 4096 || height > 4096)) {
    std::fprintf (stderr, "mocap-game: --size takes WIDTHxHEIGHT, 16 to 4096 each, not \"%s\"\n",
        size);
    return 1;
  }
  if (frames < 0) {
    std::fprintf (stderr, "mocap-game: --frames takes a count of frames, not %" G_GINT64_FORMAT
        "\n", frames);
    return 1;
  }
  if (!source.empty () && (motion || size)) {
    std::fprintf (stderr, "mocap-game: --motion and --size are for the default source, "
        "mocapsrc; with a SOURCE of your own put them in it\n");
    return 1;
  }
  if (source.empty ()) {
    const std::string bvh = motion ? motion : default_motion ();
    if (!g_file_test (bvh.c_str (), G_FILE_TEST_IS_REGULAR)) {
      std::fprintf (stderr, "mocap-game: there is no motion \"%s\"%s\n", bvh.c_str (),
          motion ? "" : ": run it from the source tree, set MOCAP_DATA_DIR or give --motion");
      return 1;
    }
    /* lead-in: a second and a half of the empty street, for bgsubtract to learn it */
    source = "mocapsrc motion=" + quoted (bvh) + " lead-in=1.5 background=scene ! "
        "video/x-raw,width=" + std::to_string (width) + ",height=" + std::to_string (height) +
        ",framerate=30/1";
  }
  const std::string file = output ? output : "game.webm";
  const std::string treefilter = tree ? "treefilter tree=" + quoted (tree) : "treefilter";
  const std::string description = source + " ! videoconvert ! bgsubtract ! silpyramid ! " +
      treefilter + " ! gesture pose=" + (truth ? "truth" : "estimate") +
      " ! poseoverlay ! videoconvert ! video/x-raw,format=BGRx ! videobox name=" + STAGE_NAME +
      " ! videoconvert ! vp8enc deadline=1 cpu-used=8 target-bitrate=2000000 ! webmmux ! "
      "filesink location=" + quoted (file);

  App app;
  app.truth = truth;
  app.max_frames = (guint64) frames;
  app.pipeline = gst_parse_launch (description.c_str (), &error);
  if (error) {
    std::fprintf (stderr, "mocap-game: cannot make the pipeline: %s\n%s\n", error->message,
        g_error_matches (error, GST_PARSE_ERROR, GST_PARSE_ERROR_NO_SUCH_ELEMENT) ?
        "  (is the mocap plugin on GST_PLUGIN_PATH? From the source tree: . pipelines/env.sh)\n"
        : "");
    g_error_free (error);
    if (app.pipeline)
      gst_object_unref (app.pipeline);
    return 1;
  }
  app.stage = gst_bin_get_by_name (GST_BIN (app.pipeline), STAGE_NAME);
  GstPad *in = gst_element_get_static_pad (app.stage, "sink");
  GstPad *out = gst_element_get_static_pad (app.stage, "src");
  gst_pad_add_probe (in, (GstPadProbeType) (GST_PAD_PROBE_TYPE_BUFFER |
          GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM), on_picture, &app, NULL);
  gst_pad_add_probe (out, GST_PAD_PROBE_TYPE_BUFFER, on_frame, &app, NULL);
  gst_object_unref (in);
  gst_object_unref (out);

  GstBus *bus = gst_element_get_bus (app.pipeline);
  gst_bus_set_sync_handler (bus, on_sync_message, &app, NULL);
  gst_bus_add_watch (bus, on_message, &app);
  app.loop = g_main_loop_new (NULL, FALSE);
  g_unix_signal_add (SIGINT, on_interrupt, &app);

  std::printf ("mocap-game: moves and the avatar's place from %s; writing %s\n",
      truth ? "mocapsrc's ground truth (--truth)" : "treefilter's estimate", file.c_str ());
  std::fflush (stdout);
  const auto started = std::chrono::steady_clock::now ();
  if (gst_element_set_state (app.pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
    /* The element that failed has said why on the bus. */
    GstMessage *failure = gst_bus_pop_filtered (bus, GST_MESSAGE_ERROR);
    if (failure) {
      print_message (failure, "Error");
      gst_message_unref (failure);
    } else {
      std::fprintf (stderr, "mocap-game: the pipeline would not start\n");
    }
    app.exit_status = 1;
  } else {
    g_main_loop_run (app.loop);
  }
  const double wall = std::chrono::duration < double >(std::chrono::steady_clock::now () -
      started).count ();
  gst_element_set_state (app.pipeline, GST_STATE_NULL);
  gst_bus_remove_watch (bus);
  gst_bus_set_sync_handler (bus, NULL, NULL, NULL);

  const mocap_game::GameState & g = app.game.state ();
  if (app.frames_drawn == 0) {
    std::fprintf (stderr, "mocap-game: no frame was played; nothing written to %s\n",
        file.c_str ());
    app.exit_status = 1;
  } else if (g.over)
    std::printf ("Game over at %.3f s: %s\n", g.time, g.won ? "you win" : "you lose");
  else
    std::printf ("The stream ended at %.3f s with the game undecided\n", g.time);
  if (app.frames_drawn > 0)
    std::printf ("Score %d: dealt %d damage, dodged %d of %d attacks, took %d; you %d/%d, "
      "opponent %d/%d\n", app.game.score (), g.damage_dealt, g.dodged, g.attacks,
      g.damage_taken, g.player_health, app.game.rules ().player_health, g.opponent_health,
      app.game.rules ().opponent_health);
  if (app.frames_drawn > 0)
    std::printf ("%s %s: %" G_GUINT64_FORMAT " frames (%" G_GUINT64_FORMAT " with a tracked pose) "
      "in %.1f s, %.1f frames/s\n", app.exit_status ? "Wrote part of" : "Wrote", file.c_str (),
      app.frames_drawn, app.poses, wall, wall > 0 ? app.frames_drawn / wall : 0.0);

  g_main_loop_unref (app.loop);
  gst_object_unref (bus);
  gst_object_unref (app.stage);
  gst_object_unref (app.pipeline);
  g_free (output);
  g_free (motion);
  g_free (size);
  g_free (tree);
  return app.exit_status;
}
