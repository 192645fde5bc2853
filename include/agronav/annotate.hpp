// The picture a person looks at: the overlay with every detected line in
// cyan, the lane boundaries highlighted, the centerline in red over the
// bottom third, and the status and steering as text.
#pragma once

#include <opencv2/core.hpp>

#include "agronav/pipeline.hpp"

namespace agronav {

cv::Mat DrawResult(const FrameResult& result);

}  // namespace agronav
