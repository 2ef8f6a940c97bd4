// The contact sheet of a stimulus set: one frame per stimulus, laid out over the protocol's
// stimulus space and labelled with parameter values, so the whole set is inspected at a glance.
//
// Layout: the first space variable runs along the columns, the second down the rows (a grid
// for a 2D space, as in seed Fig. 3.17); further variables split the rows, each row labelled
// with their values. Without space variables (explicit point lists) the cells fill a near-square
// grid labelled with the stimulus id.
#pragma once

#include "core/image.hpp"

#include <map>
#include <string>
#include <vector>

namespace apparatus::stimuli {

struct ContactSheetItem {
  std::string id;
  std::map<std::string, double> coordinates;  // the stimulus's values of the space variables
  core::Image image;                           // display-referred R, G, B in [0, 1]
};

struct ContactSheetOptions {
  std::vector<std::string> axes;  // space variables, in protocol order
  std::string title;
  int cellSize = 160;             // thumbnail's longest side in pixels
  float background = 0.18f;       // display-referred gray behind the cells
  float textValue = 0.92f;
};

// Returns a display-referred RGB image (write it with PngWriteOptions::encodeSrgb = false).
core::Image makeContactSheet(const std::vector<ContactSheetItem>& items,
                             const ContactSheetOptions& options);

// "0.1417", "0.8333", "20": up to four significant digits, no trailing zeros.
std::string formatParameter(double value);

}  // namespace apparatus::stimuli
