// The picture a person looks at: the overlay with every detected line in
// cyan, the lane boundaries highlighted, the centerline in red over the
// bottom third, and the status and steering as text; for a navigator's
// frame also the tracked steering: its state and values as a third line of
// text, and a green marker at the bottom row where the tracked lane centre is.
#pragma once

#include <opencv2/core.hpp>

#include "agronav/navigator.hpp"
#include "agronav/pipeline.hpp"

namespace agronav {

cv::Mat DrawResult(const FrameResult& result);
cv::Mat DrawState(const NavState& state);

}  // namespace agronav
