/* The metadata library: the metas' transforms through real elements, and the skeleton API.
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include <gst/check/gstcheck.h>
#include <gst/check/gstharness.h>

#include "common/frames.h"
#include "gst/mocap/mocapmeta.h"

static GstBuffer *
frame_with_metas (GBytes ** storage_out)
{
  GstBuffer *buffer = mocap_test::make_bgr_frame (320, 240, mocap_test::Box (), 0);

  GstMocapPoseMeta *pose = gst_buffer_add_mocap_pose_meta (buffer);
  pose->state = GST_MOCAP_TRACKING_TRACKING;
  pose->confidence = 0.75f;
  pose->node_id = 1234;
  g_strlcpy (pose->body, "M-Y5", sizeof (pose->body));
  pose->frame_width = 320;
  pose->frame_height = 240;
  for (guint j = 0; j < GST_MOCAP_N_JOINTS; j++) {
    pose->joints_2d[j][0] = 10.0f + j;
    pose->joints_2d[j][1] = 200.0f - j;
    pose->joints_3d[j][2] = 3500.0f;
  }

  GstMocapPoseMeta *truth = gst_buffer_add_mocap_pose_meta (buffer);
  truth->ground_truth = TRUE;
  truth->joints_2d[0][0] = 99.0f;

  const gsize n = 32 * 24;
  GBytes *storage = g_bytes_new_take (g_malloc0 (n), n);
  GstMocapSilhouetteMeta *sil = gst_buffer_add_mocap_silhouette_meta (buffer, storage);
  sil->state = GST_MOCAP_SILHOUETTE_READY;
  sil->mask = GstMocapPlane { GST_MOCAP_PLANE_U8, 32, 24, 32, g_bytes_get_data (storage, NULL) };
  sil->person = GstMocapRect { 3, 4, 5, 6 };

  GstMocapPyramidMeta *pyr = gst_buffer_add_mocap_pyramid_meta (buffer, storage);
  pyr->n_levels = 1;
  pyr->levels[0].width = 32;
  pyr->levels[0].height = 24;
  pyr->levels[0].mask = sil->mask;
  pyr->window = GstMocapRect { -2, -3, 40, 30 };

  *storage_out = storage;
  return buffer;
}

static guint
count_metas (GstBuffer * buffer, GType api)
{
  guint n = 0;
  gpointer state = NULL;
  while (gst_buffer_iterate_meta_filtered (buffer, &state, api))
    n++;
  return n;
}

static void
check_frame_metas_kept (GstBuffer * out, GBytes * storage)
{
  fail_unless_equals_int (count_metas (out, GST_MOCAP_SILHOUETTE_META_API_TYPE), 1);
  fail_unless_equals_int (count_metas (out, GST_MOCAP_PYRAMID_META_API_TYPE), 1);
  GstMocapSilhouetteMeta *sil = gst_buffer_get_mocap_silhouette_meta (out);
  fail_unless (sil->mask.data == g_bytes_get_data (storage, NULL), "pixels are shared");
  fail_unless (sil->person.x == 3 && sil->person.height == 6);
  GstMocapPyramidMeta *pyr = gst_buffer_get_mocap_pyramid_meta (out);
  fail_unless (pyr->n_levels == 1 && pyr->levels[0].mask.data == sil->mask.data);
  fail_unless (pyr->window.x == -2 && pyr->window.width == 40);
}

GST_START_TEST (test_videoscale_scales_the_pose)
{
  GstHarness *h = gst_harness_new_parse ("videoscale ! capsfilter caps=video/x-raw,width=640,height=480");
  gchar *caps = mocap_test::bgr_caps (320, 240);
  gst_harness_set_src_caps_str (h, caps);
  g_free (caps);
  GBytes *storage;
  GstBuffer *out = gst_harness_push_and_pull (h, frame_with_metas (&storage));
  fail_unless (out != NULL);

  fail_unless_equals_int (count_metas (out, GST_MOCAP_POSE_META_API_TYPE), 2);
  GstMocapPoseMeta *pose = gst_buffer_get_mocap_pose_meta (out, FALSE);
  fail_unless (pose != NULL);
  fail_unless_equals_int (pose->frame_width, 640);
  fail_unless_equals_int (pose->frame_height, 480);
  for (guint j = 0; j < GST_MOCAP_N_JOINTS; j++) {
    /* pixel centres map to pixel centres: (x + 0.5)·2 − 0.5 */
    fail_unless (G_APPROX_VALUE (pose->joints_2d[j][0], (10.0f + j + 0.5f) * 2 - 0.5f, 1e-4f));
    fail_unless (G_APPROX_VALUE (pose->joints_2d[j][1], (200.0f - j + 0.5f) * 2 - 0.5f, 1e-4f));
    fail_unless (pose->joints_3d[j][2] == 3500.0f, "3D joints are not pixels");
  }
  fail_unless (pose->node_id == 1234 && pose->state == GST_MOCAP_TRACKING_TRACKING);
  fail_unless_equals_string (pose->body, "M-Y5");
  GstMocapPoseMeta *truth = gst_buffer_get_mocap_pose_meta (out, TRUE);
  fail_unless (truth != NULL && truth->ground_truth);
  fail_unless (G_APPROX_VALUE (truth->joints_2d[0][0], 198.5f, 1e-4f));

  check_frame_metas_kept (out, storage);
  gst_buffer_unref (out);
  g_bytes_unref (storage);
  gst_harness_teardown (h);
}
GST_END_TEST;

GST_START_TEST (test_videoconvert_keeps_everything)
{
  GstHarness *h = gst_harness_new_parse ("videoconvert ! capsfilter caps=video/x-raw,format=I420");
  gchar *caps = mocap_test::bgr_caps (320, 240);
  gst_harness_set_src_caps_str (h, caps);
  g_free (caps);
  GBytes *storage;
  GstBuffer *out = gst_harness_push_and_pull (h, frame_with_metas (&storage));
  GstMocapPoseMeta *pose = gst_buffer_get_mocap_pose_meta (out, FALSE);
  fail_unless (pose != NULL && pose->joints_2d[5][0] == 15.0f && pose->frame_width == 320);
  check_frame_metas_kept (out, storage);
  gst_buffer_unref (out);
  g_bytes_unref (storage);
  gst_harness_teardown (h);
}
GST_END_TEST;

GST_START_TEST (test_buffer_copy_shares_pixels)
{
  GBytes *storage;
  GstBuffer *buffer = frame_with_metas (&storage);
  GstBuffer *copy = gst_buffer_copy_deep (buffer);
  gst_buffer_unref (buffer);
  check_frame_metas_kept (copy, storage);
  fail_unless_equals_int (count_metas (copy, GST_MOCAP_POSE_META_API_TYPE), 2);
  gst_buffer_unref (copy);
  /* the storage outlives the buffers only through our reference */
  g_bytes_unref (storage);
}
GST_END_TEST;

GST_START_TEST (test_pose_meta_defaults)
{
  GstBuffer *buffer = gst_buffer_new ();
  GstMocapPoseMeta *pose = gst_buffer_add_mocap_pose_meta (buffer);
  fail_unless_equals_int (pose->state, GST_MOCAP_TRACKING_INITIALISING);
  fail_unless (pose->node_id == GST_MOCAP_NO_NODE);
  fail_unless (!pose->ground_truth);
  for (guint j = 0; j < GST_MOCAP_N_JOINTS; j++)
    fail_unless (pose->joint_rotations[j][3] == 1.0f && pose->joint_rotations[j][0] == 0.0f);
  fail_unless (gst_buffer_get_mocap_pose_meta (buffer, TRUE) == NULL);
  fail_unless (gst_buffer_get_mocap_pose_meta (buffer, FALSE) == pose);
  gst_buffer_unref (buffer);
}
GST_END_TEST;

GST_START_TEST (test_skeleton_api)
{
  fail_unless_equals_int (GST_MOCAP_N_JOINTS, 27);
  fail_unless_equals_string (gst_mocap_joint_get_name (GST_MOCAP_JOINT_HIPS), "Hips");
  fail_unless_equals_string (gst_mocap_joint_get_name (GST_MOCAP_JOINT_RIGHT_FORE_ARM),
      "RightForeArm");
  fail_unless (gst_mocap_joint_get_name (27) == NULL);
  fail_unless_equals_int (gst_mocap_joint_get_parent (GST_MOCAP_JOINT_HIPS), -1);
  fail_unless_equals_int (gst_mocap_joint_get_parent (GST_MOCAP_JOINT_LEFT_FORE_ARM),
      GST_MOCAP_JOINT_LEFT_ARM);
  fail_unless_equals_int (gst_mocap_joint_from_name ("LeftToeBase"), GST_MOCAP_JOINT_LEFT_TOE_BASE);
  fail_unless_equals_int (gst_mocap_joint_from_name ("LHipJoint"), -1);
  fail_unless_equals_int (gst_mocap_joint_get_body_part (GST_MOCAP_JOINT_RIGHT_LEG),
      GST_MOCAP_BODY_PART_RIGHT_SHIN);
  fail_unless_equals_string (gst_mocap_body_part_get_name (GST_MOCAP_BODY_PART_LEFT_LOWER_ARM),
      "left-lower-arm");
  fail_unless (gst_mocap_body_part_get_name (GST_MOCAP_N_BODY_PARTS) == NULL);
  fail_unless_equals_string (gst_mocap_tracking_state_get_name (GST_MOCAP_TRACKING_LOST), "lost");
  fail_unless_equals_string (gst_mocap_tracking_state_get_name (GST_MOCAP_TRACKING_INITIALISING),
      "initialising");
  fail_unless (gst_mocap_tracking_state_get_name ((GstMocapTrackingState) 7) == NULL);

  /* has_pose: an estimate needs a node; the truth has none; lost holds nothing */
  GstBuffer *buffer = gst_buffer_new ();
  GstMocapPoseMeta *pose = gst_buffer_add_mocap_pose_meta (buffer);
  fail_if (gst_mocap_pose_meta_has_pose (pose));       /* initialising, no node */
  pose->node_id = 7;
  fail_unless (gst_mocap_pose_meta_has_pose (pose));
  pose->state = GST_MOCAP_TRACKING_LOST;
  fail_if (gst_mocap_pose_meta_has_pose (pose));
  pose->state = GST_MOCAP_TRACKING_TRACKING;
  pose->node_id = GST_MOCAP_NO_NODE;
  pose->ground_truth = TRUE;
  fail_unless (gst_mocap_pose_meta_has_pose (pose));
  gst_buffer_unref (buffer);
  for (guint j = 1; j < GST_MOCAP_N_JOINTS; j++)
    fail_unless (gst_mocap_joint_get_parent (j) < (gint) j);
  GEnumClass *e = (GEnumClass *) g_type_class_ref (GST_TYPE_MOCAP_TRACKING_STATE);
  fail_unless_equals_string (g_enum_get_value (e, GST_MOCAP_TRACKING_LOST)->value_nick, "lost");
  g_type_class_unref (e);
}
GST_END_TEST;

static Suite *
mocapmeta_suite (void)
{
  Suite *s = suite_create ("mocapmeta");
  TCase *tc = tcase_create ("general");
  suite_add_tcase (s, tc);
  tcase_add_test (tc, test_videoscale_scales_the_pose);
  tcase_add_test (tc, test_videoconvert_keeps_everything);
  tcase_add_test (tc, test_buffer_copy_shares_pixels);
  tcase_add_test (tc, test_pose_meta_defaults);
  tcase_add_test (tc, test_skeleton_api);
  return s;
}

GST_CHECK_MAIN (mocapmeta);
