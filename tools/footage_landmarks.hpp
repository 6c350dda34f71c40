// The background landmarks of `hierface redub` (issue 21): footage may show
// several faces, so the tracking pass also records every detected face,
// ranks them (track::rankFaces: the largest and most frequent first) and
// follows the one asked for.
#pragma once

#include "hierface/core/corpus.hpp"
#include "hierface/gst/redub_job.hpp"

#include <string>

namespace hf::cli {

// face < 0: the main face, from the cache of `hierface track` when it has
// the clip, else tracked now and cached. face >= 0: that face in the
// ranking, tracked now (not cached: other commands follow the main face).
// Throws UsageError when the footage shows fewer faces than face + 1.
gst::BackgroundTrack footageLandmarks(const ClipEntry& clip, const std::string& predictor, int face);

}  // namespace hf::cli
