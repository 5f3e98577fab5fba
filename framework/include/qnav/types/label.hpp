#pragma once
#include <string>

namespace qnav {

// A category label in one spelling: lower case, trimmed, blanks and underscores collapsed to
// one space, so "Dining_Table " and "dining table" name one class. Label encoders and
// detectors' label tables compare labels in this form.
std::string normalized_label(const std::string& label);

}  // namespace qnav
