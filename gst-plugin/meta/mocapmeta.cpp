/* gst-mocap — metadata library.
 *
 * Each meta follows GstVideoRegionOfInterestMeta: an API type with honest tags, a GstMetaInfo
 * with init / free / transform, both registered once. The silhouette and pyramid metas cover
 * the whole frame at their own resolution, so a rescale keeps them as they are; the pose meta's
 * 2D joints follow a rescale.
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include "gst/mocap/mocapmeta.h"

#include <cstring>

/* ---------------------------------------------------------------------------------------------
 * Enum types
 * ------------------------------------------------------------------------------------------- */

GType
gst_mocap_silhouette_state_get_type (void)
{
  static gsize type = 0;
  static const GEnumValue values[] = {
    {GST_MOCAP_SILHOUETTE_LEARNING, "Learning the background", "learning"},
    {GST_MOCAP_SILHOUETTE_READY, "Ready", "ready"},
    {0, NULL, NULL},
  };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, g_enum_register_static ("GstMocapSilhouetteState", values));
  return (GType) type;
}

GType
gst_mocap_distance_get_type (void)
{
  static gsize type = 0;
  static const GEnumValue values[] = {
    {GST_MOCAP_DISTANCE_XOR, "XOR: every mismatched pixel weighs 1 (eq. 4)", "xor"},
    {GST_MOCAP_DISTANCE_WXOR,
        "Core-weighted XOR: w = D(S) + alpha*D(inverse S) (eq. 5, 6)", "wxor"},
    {GST_MOCAP_DISTANCE_NWXOR,
          "Normalised core-weighted XOR: equal weight along the shape skeleton (eq. 7)",
        "nwxor"},
    {0, NULL, NULL},
  };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, g_enum_register_static ("GstMocapDistance", values));
  return (GType) type;
}

GType
gst_mocap_tracking_state_get_type (void)
{
  static gsize type = 0;
  static const GEnumValue values[] = {
    {GST_MOCAP_TRACKING_INITIALISING, "Initialising: detecting the pose", "initialising"},
    {GST_MOCAP_TRACKING_TRACKING, "Tracking", "tracking"},
    {GST_MOCAP_TRACKING_LOST, "Lost", "lost"},
    {0, NULL, NULL},
  };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, g_enum_register_static ("GstMocapTrackingState", values));
  return (GType) type;
}

const gchar *
gst_mocap_tracking_state_get_name (GstMocapTrackingState state)
{
  switch (state) {
    case GST_MOCAP_TRACKING_INITIALISING:
      return "initialising";
    case GST_MOCAP_TRACKING_TRACKING:
      return "tracking";
    case GST_MOCAP_TRACKING_LOST:
      return "lost";
  }
  return NULL;
}

/* ---------------------------------------------------------------------------------------------
 * Skeleton
 * ------------------------------------------------------------------------------------------- */

static const gchar *const joint_names[GST_MOCAP_N_JOINTS] = {
#define GST_MOCAP_X(e, name, parent, part) name,
  MOCAP_SKELETON_JOINTS (GST_MOCAP_X)
#undef GST_MOCAP_X
};

static const gint joint_parents[GST_MOCAP_N_JOINTS] = {
#define GST_MOCAP_X(e, name, parent, part) parent,
  MOCAP_SKELETON_JOINTS (GST_MOCAP_X)
#undef GST_MOCAP_X
};

static const gint joint_parts[GST_MOCAP_N_JOINTS] = {
#define GST_MOCAP_X(e, name, parent, part) GST_MOCAP_BODY_PART_##part,
  MOCAP_SKELETON_JOINTS (GST_MOCAP_X)
#undef GST_MOCAP_X
};

static const gchar *const body_part_names[GST_MOCAP_N_BODY_PARTS] = {
#define GST_MOCAP_X(e, name) name,
  MOCAP_BODY_PARTS (GST_MOCAP_X)
#undef GST_MOCAP_X
};

const gchar *
gst_mocap_joint_get_name (guint joint)
{
  return joint < GST_MOCAP_N_JOINTS ? joint_names[joint] : NULL;
}

gint
gst_mocap_joint_get_parent (guint joint)
{
  return joint < GST_MOCAP_N_JOINTS ? joint_parents[joint] : -1;
}

gint
gst_mocap_joint_get_body_part (guint joint)
{
  return joint < GST_MOCAP_N_JOINTS ? joint_parts[joint] : -1;
}

gint
gst_mocap_joint_from_name (const gchar * name)
{
  g_return_val_if_fail (name != NULL, -1);
  for (gint i = 0; i < GST_MOCAP_N_JOINTS; i++)
    if (g_str_equal (joint_names[i], name))
      return i;
  return -1;
}

const gchar *
gst_mocap_body_part_get_name (guint part)
{
  return part < GST_MOCAP_N_BODY_PARTS ? body_part_names[part] : NULL;
}

/* ---------------------------------------------------------------------------------------------
 * Helpers shared by the metas
 * ------------------------------------------------------------------------------------------- */

/* The frame-covering metas: copied as they are by a copy and by a rescale (their planes are at
 * their own resolution and map to the whole frame); any other transform (a crop, a flip) would
 * need the pixels moved and is refused, so the meta is dropped rather than wrong. */
static gboolean
is_copy_or_scale (GQuark type, gpointer data)
{
  if (GST_META_TRANSFORM_IS_COPY (type)) {
    GstMetaTransformCopy *copy = (GstMetaTransformCopy *) data;
    return !copy->region;
  }
  return GST_VIDEO_META_TRANSFORM_IS_SCALE (type);
}

/* ---------------------------------------------------------------------------------------------
 * Silhouette meta
 * ------------------------------------------------------------------------------------------- */

GType
gst_mocap_silhouette_meta_api_get_type (void)
{
  static gsize type = 0;
  static const gchar *tags[] = { GST_META_TAG_VIDEO_STR, NULL };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, gst_meta_api_type_register ("GstMocapSilhouetteMetaAPI", tags));
  return (GType) type;
}

static gboolean
silhouette_meta_init (GstMeta * meta, gpointer params, GstBuffer * buffer)
{
  GstMocapSilhouetteMeta *smeta = (GstMocapSilhouetteMeta *) meta;
  memset ((guint8 *) smeta + sizeof (GstMeta), 0, sizeof (*smeta) - sizeof (GstMeta));
  return TRUE;
}

static void
silhouette_meta_free (GstMeta * meta, GstBuffer * buffer)
{
  GstMocapSilhouetteMeta *smeta = (GstMocapSilhouetteMeta *) meta;
  g_clear_pointer (&smeta->storage, g_bytes_unref);
}

static gboolean
silhouette_meta_transform (GstBuffer * dest, GstMeta * meta, GstBuffer * buffer, GQuark type,
    gpointer data)
{
  GstMocapSilhouetteMeta *smeta = (GstMocapSilhouetteMeta *) meta;
  if (!is_copy_or_scale (type, data))
    return FALSE;
  GstMocapSilhouetteMeta *dmeta = gst_buffer_add_mocap_silhouette_meta (dest, smeta->storage);
  if (!dmeta)
    return FALSE;
  GBytes *storage = dmeta->storage;
  memcpy ((guint8 *) dmeta + sizeof (GstMeta), (guint8 *) smeta + sizeof (GstMeta),
      sizeof (*smeta) - sizeof (GstMeta));
  dmeta->storage = storage;
  return TRUE;
}

const GstMetaInfo *
gst_mocap_silhouette_meta_get_info (void)
{
  static const GstMetaInfo *info = NULL;
  if (g_once_init_enter ((GstMetaInfo **) & info)) {
    const GstMetaInfo *mi = gst_meta_register (GST_MOCAP_SILHOUETTE_META_API_TYPE,
        "GstMocapSilhouetteMeta", sizeof (GstMocapSilhouetteMeta), silhouette_meta_init,
        silhouette_meta_free, silhouette_meta_transform);
    g_once_init_leave ((GstMetaInfo **) & info, (GstMetaInfo *) mi);
  }
  return info;
}

GstMocapSilhouetteMeta *
gst_buffer_add_mocap_silhouette_meta (GstBuffer * buffer, GBytes * storage)
{
  g_return_val_if_fail (GST_IS_BUFFER (buffer), NULL);
  GstMocapSilhouetteMeta *meta = (GstMocapSilhouetteMeta *) gst_buffer_add_meta (buffer,
      GST_MOCAP_SILHOUETTE_META_INFO, NULL);
  if (meta && storage)
    meta->storage = g_bytes_ref (storage);
  return meta;
}

/* ---------------------------------------------------------------------------------------------
 * Pyramid meta
 * ------------------------------------------------------------------------------------------- */

GType
gst_mocap_pyramid_meta_api_get_type (void)
{
  static gsize type = 0;
  static const gchar *tags[] = { GST_META_TAG_VIDEO_STR, NULL };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, gst_meta_api_type_register ("GstMocapPyramidMetaAPI", tags));
  return (GType) type;
}

static gboolean
pyramid_meta_init (GstMeta * meta, gpointer params, GstBuffer * buffer)
{
  GstMocapPyramidMeta *pmeta = (GstMocapPyramidMeta *) meta;
  memset ((guint8 *) pmeta + sizeof (GstMeta), 0, sizeof (*pmeta) - sizeof (GstMeta));
  return TRUE;
}

static void
pyramid_meta_free (GstMeta * meta, GstBuffer * buffer)
{
  GstMocapPyramidMeta *pmeta = (GstMocapPyramidMeta *) meta;
  g_clear_pointer (&pmeta->storage, g_bytes_unref);
}

static gboolean
pyramid_meta_transform (GstBuffer * dest, GstMeta * meta, GstBuffer * buffer, GQuark type,
    gpointer data)
{
  GstMocapPyramidMeta *smeta = (GstMocapPyramidMeta *) meta;
  if (!is_copy_or_scale (type, data))
    return FALSE;
  GstMocapPyramidMeta *dmeta = gst_buffer_add_mocap_pyramid_meta (dest, smeta->storage);
  if (!dmeta)
    return FALSE;
  GBytes *storage = dmeta->storage;
  memcpy ((guint8 *) dmeta + sizeof (GstMeta), (guint8 *) smeta + sizeof (GstMeta),
      sizeof (*smeta) - sizeof (GstMeta));
  dmeta->storage = storage;
  return TRUE;
}

const GstMetaInfo *
gst_mocap_pyramid_meta_get_info (void)
{
  static const GstMetaInfo *info = NULL;
  if (g_once_init_enter ((GstMetaInfo **) & info)) {
    const GstMetaInfo *mi = gst_meta_register (GST_MOCAP_PYRAMID_META_API_TYPE,
        "GstMocapPyramidMeta", sizeof (GstMocapPyramidMeta), pyramid_meta_init,
        pyramid_meta_free, pyramid_meta_transform);
    g_once_init_leave ((GstMetaInfo **) & info, (GstMetaInfo *) mi);
  }
  return info;
}

GstMocapPyramidMeta *
gst_buffer_add_mocap_pyramid_meta (GstBuffer * buffer, GBytes * storage)
{
  g_return_val_if_fail (GST_IS_BUFFER (buffer), NULL);
  GstMocapPyramidMeta *meta = (GstMocapPyramidMeta *) gst_buffer_add_meta (buffer,
      GST_MOCAP_PYRAMID_META_INFO, NULL);
  if (meta && storage)
    meta->storage = g_bytes_ref (storage);
  return meta;
}

/* ---------------------------------------------------------------------------------------------
 * Pose meta
 * ------------------------------------------------------------------------------------------- */

GType
gst_mocap_pose_meta_api_get_type (void)
{
  static gsize type = 0;
  /* "size": the 2D joints are in pixels of the buffer, so a rescale must transform them */
  static const gchar *tags[] = { GST_META_TAG_VIDEO_STR, GST_META_TAG_VIDEO_SIZE_STR, NULL };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, gst_meta_api_type_register ("GstMocapPoseMetaAPI", tags));
  return (GType) type;
}

static gboolean
pose_meta_init (GstMeta * meta, gpointer params, GstBuffer * buffer)
{
  GstMocapPoseMeta *pmeta = (GstMocapPoseMeta *) meta;
  memset ((guint8 *) pmeta + sizeof (GstMeta), 0, sizeof (*pmeta) - sizeof (GstMeta));
  pmeta->state = GST_MOCAP_TRACKING_INITIALISING;
  pmeta->node_id = GST_MOCAP_NO_NODE;
  for (guint j = 0; j < GST_MOCAP_N_JOINTS; j++)
    pmeta->joint_rotations[j][3] = 1.0f;
  return TRUE;
}

static gboolean
pose_meta_transform (GstBuffer * dest, GstMeta * meta, GstBuffer * buffer, GQuark type,
    gpointer data)
{
  GstMocapPoseMeta *smeta = (GstMocapPoseMeta *) meta;
  gdouble sx = 1.0, sy = 1.0;

  if (GST_META_TRANSFORM_IS_COPY (type)) {
    if (((GstMetaTransformCopy *) data)->region)
      return FALSE;
  } else if (GST_VIDEO_META_TRANSFORM_IS_SCALE (type)) {
    GstVideoMetaTransform *trans = (GstVideoMetaTransform *) data;
    gint in_w = GST_VIDEO_INFO_WIDTH (trans->in_info);
    gint in_h = GST_VIDEO_INFO_HEIGHT (trans->in_info);
    if (in_w <= 0 || in_h <= 0)
      return FALSE;
    sx = (gdouble) GST_VIDEO_INFO_WIDTH (trans->out_info) / in_w;
    sy = (gdouble) GST_VIDEO_INFO_HEIGHT (trans->out_info) / in_h;
  } else {
    return FALSE;
  }

  GstMocapPoseMeta *dmeta = gst_buffer_add_mocap_pose_meta (dest);
  if (!dmeta)
    return FALSE;
  memcpy ((guint8 *) dmeta + sizeof (GstMeta), (guint8 *) smeta + sizeof (GstMeta),
      sizeof (*smeta) - sizeof (GstMeta));
  if (sx != 1.0 || sy != 1.0) {
    for (guint j = 0; j < GST_MOCAP_N_JOINTS; j++) {
      /* pixel centres map to pixel centres */
      dmeta->joints_2d[j][0] = (gfloat) ((smeta->joints_2d[j][0] + 0.5) * sx - 0.5);
      dmeta->joints_2d[j][1] = (gfloat) ((smeta->joints_2d[j][1] + 0.5) * sy - 0.5);
    }
    dmeta->frame_width = (guint) (smeta->frame_width * sx + 0.5);
    dmeta->frame_height = (guint) (smeta->frame_height * sy + 0.5);
  }
  return TRUE;
}

const GstMetaInfo *
gst_mocap_pose_meta_get_info (void)
{
  static const GstMetaInfo *info = NULL;
  if (g_once_init_enter ((GstMetaInfo **) & info)) {
    const GstMetaInfo *mi = gst_meta_register (GST_MOCAP_POSE_META_API_TYPE,
        "GstMocapPoseMeta", sizeof (GstMocapPoseMeta), pose_meta_init,
        (GstMetaFreeFunction) NULL, pose_meta_transform);
    g_once_init_leave ((GstMetaInfo **) & info, (GstMetaInfo *) mi);
  }
  return info;
}

GstMocapPoseMeta *
gst_buffer_add_mocap_pose_meta (GstBuffer * buffer)
{
  g_return_val_if_fail (GST_IS_BUFFER (buffer), NULL);
  return (GstMocapPoseMeta *) gst_buffer_add_meta (buffer, GST_MOCAP_POSE_META_INFO, NULL);
}

gboolean
gst_mocap_pose_meta_has_pose (const GstMocapPoseMeta * meta)
{
  g_return_val_if_fail (meta != NULL, FALSE);
  return meta->state != GST_MOCAP_TRACKING_LOST &&
      (meta->ground_truth || meta->node_id != GST_MOCAP_NO_NODE);
}

GstMocapPoseMeta *
gst_buffer_get_mocap_pose_meta (GstBuffer * buffer, gboolean ground_truth)
{
  g_return_val_if_fail (GST_IS_BUFFER (buffer), NULL);
  gpointer state = NULL;
  GstMeta *meta;
  while ((meta = gst_buffer_iterate_meta_filtered (buffer, &state,
              GST_MOCAP_POSE_META_API_TYPE))) {
    GstMocapPoseMeta *pmeta = (GstMocapPoseMeta *) meta;
    if (!pmeta->ground_truth == !ground_truth)
      return pmeta;
  }
  return NULL;
}

/* ---------------------------------------------------------------------------------------------
 * Gesture meta
 * ------------------------------------------------------------------------------------------- */

GType
gst_mocap_gesture_meta_api_get_type (void)
{
  static gsize type = 0;
  static const gchar *tags[] = { NULL };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, gst_meta_api_type_register ("GstMocapGestureMetaAPI", tags));
  return (GType) type;
}

static gboolean
gesture_meta_init (GstMeta * meta, gpointer params, GstBuffer * buffer)
{
  GstMocapGestureMeta *gmeta = (GstMocapGestureMeta *) meta;
  memset ((guint8 *) gmeta + sizeof (GstMeta), 0, sizeof (*gmeta) - sizeof (GstMeta));
  return TRUE;
}

static gboolean
gesture_meta_transform (GstBuffer * dest, GstMeta * meta, GstBuffer * buffer, GQuark type,
    gpointer data)
{
  /* about time, not pixels: every transform keeps it */
  GstMocapGestureMeta *smeta = (GstMocapGestureMeta *) meta;
  GstMocapGestureMeta *dmeta = gst_buffer_add_mocap_gesture_meta (dest);
  if (!dmeta)
    return FALSE;
  memcpy ((guint8 *) dmeta + sizeof (GstMeta), (guint8 *) smeta + sizeof (GstMeta),
      sizeof (*smeta) - sizeof (GstMeta));
  return TRUE;
}

const GstMetaInfo *
gst_mocap_gesture_meta_get_info (void)
{
  static const GstMetaInfo *info = NULL;
  if (g_once_init_enter ((GstMetaInfo **) & info)) {
    const GstMetaInfo *mi = gst_meta_register (GST_MOCAP_GESTURE_META_API_TYPE,
        "GstMocapGestureMeta", sizeof (GstMocapGestureMeta), gesture_meta_init,
        (GstMetaFreeFunction) NULL, gesture_meta_transform);
    g_once_init_leave ((GstMetaInfo **) & info, (GstMetaInfo *) mi);
  }
  return info;
}

GstMocapGestureMeta *
gst_buffer_add_mocap_gesture_meta (GstBuffer * buffer)
{
  g_return_val_if_fail (GST_IS_BUFFER (buffer), NULL);
  return (GstMocapGestureMeta *) gst_buffer_add_meta (buffer, GST_MOCAP_GESTURE_META_INFO, NULL);
}
