// The picture of mocap-game: the stage drawn into a band of the video frame, below the camera's
// picture (the application adds the band with videobox). The avatar stands under the tracked
// person, the opponent near the right edge; health bars, the last action and the opponent's
// telegraphed attack above them. OpenCV only, no GStreamer.
#pragma once

#include <opencv2/core.hpp>

#include "game.h"

namespace mocap_game {

/// @brief The band's height for a camera picture `picture_height` rows high: a third of it,
/// even (the encoder's 4:2:0 chroma), at least 16 rows.
int stageHeight(int picture_height);

/// @brief Draws the game as it is at `game.state().time` into rows [stage_top, frame.rows) of
/// `frame` (8-bit BGRx, BGRA or BGR), whatever was there. Every animation is a function of the
/// state and its time, so the same game gives the same pictures.
void drawStage(cv::Mat& frame, int stage_top, const Game& game);

}  // namespace mocap_game
