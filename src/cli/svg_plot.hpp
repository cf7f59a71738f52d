// finst — line plots as inline SVG, for the HTML report.
// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>
#include <vector>

namespace finst::cli {

/// One line of a plot: y per frame (x = index); a NaN leaves a gap.
struct PlotLine {
  std::string name;
  std::string colour;  ///< CSS colour, e.g. "#1f77b4"
  std::vector<double> y;
};

struct PlotSpec {
  std::string css_class;  ///< classes of the <svg> element ("plot pmota")
  std::string title, x_label, y_label;
  double y_min = 0, y_max = 0;  ///< y_min == y_max: from the data
  int width = 860, height = 260;
};

/// An <svg> element with axes, ticks, a legend and one polyline per run of
/// finite values of each line. Names and titles are escaped.
std::string svg_line_plot(const PlotSpec& spec, const std::vector<PlotLine>& lines);

/// Text with & < > " ' replaced by character references.
std::string html_escape(const std::string& text);

/// Tick positions covering [lo, hi] at a 1-2-5 step, about `count` of them.
std::vector<double> nice_ticks(double lo, double hi, int count);

}  // namespace finst::cli
