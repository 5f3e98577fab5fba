#pragma once
#include <string>
#include <vector>

namespace qnav {

// A category label in one spelling: lower case, trimmed, blanks and underscores collapsed to
// one space, so "Dining_Table " and "dining table" name one class. Label encoders and
// detectors' label tables compare labels in this form.
std::string normalized_label(const std::string& label);

// The 80 COCO detection classes in the order of their contiguous ids 0..79, spelled as COCO
// spells them ("couch", "potted plant", "dining table", "tv"): the vocabulary of closed-set
// detectors (CenterNet) and of one-hot label ids.
const std::vector<std::string>& coco80_labels();

}  // namespace qnav
