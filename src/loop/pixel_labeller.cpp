#include "surf/loop/pixel_labeller.h"

#include "surf/common/check.h"

namespace surf {

std::vector<int> perfect_pixel_labels(const PixelLabelRequest& request) {
  require(request.replay && request.spec && request.pairs, "perfect_pixel_labels: incomplete request");
  std::vector<PixelPair> pairs = *request.pairs;
  label_pixel_pairs(*request.replay, *request.spec, pairs);
  std::vector<int> labels;
  labels.reserve(pairs.size());
  for (const PixelPair& p : pairs) labels.push_back(p.label);
  return labels;
}

}  // namespace surf
