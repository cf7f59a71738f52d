// finst — line plots as inline SVG.
// SPDX-License-Identifier: BSD-3-Clause
#include "svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace finst::cli {

std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::vector<double> nice_ticks(double lo, double hi, int count) {
  std::vector<double> ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi) || count < 1) return {lo};
  const double raw = (hi - lo) / count;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (const double m : {1.0, 2.0, 5.0, 10.0})
    if (m * magnitude >= raw) {
      step = m * magnitude;
      break;
    }
  for (double t = std::ceil(lo / step - 1e-9) * step; t <= hi + step * 1e-9; t += step)
    ticks.push_back(std::abs(t) < step * 1e-9 ? 0.0 : t);
  return ticks;
}

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

std::string label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

std::string svg_line_plot(const PlotSpec& spec, const std::vector<PlotLine>& lines) {
  const double left = 56, right = 170, top = 30, bottom = 40;  // the legend right of the plot
  const double pw = spec.width - left - right, ph = spec.height - top - bottom;
  std::size_t n = 0;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& line : lines) {
    n = std::max(n, line.y.size());
    for (const double v : line.y)
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  if (spec.y_max > spec.y_min) {
    lo = std::min(spec.y_min, std::isfinite(lo) ? lo : spec.y_min);
    hi = std::max(spec.y_max, std::isfinite(hi) ? hi : spec.y_max);
  }
  if (!std::isfinite(lo)) lo = 0, hi = 1;
  if (!(hi > lo)) hi = lo + 1;
  const double x_hi = std::max<double>(1, static_cast<double>(n) - 1);
  const auto px = [&](double x) { return left + pw * x / x_hi; };
  const auto py = [&](double y) { return top + ph * (1 - (y - lo) / (hi - lo)); };

  std::string s;
  s += "<svg class=\"" + html_escape(spec.css_class) + "\" xmlns=\"http://www.w3.org/2000/svg\" width=\"" +
       std::to_string(spec.width) + "\" height=\"" + std::to_string(spec.height) + "\" viewBox=\"0 0 " +
       std::to_string(spec.width) + " " + std::to_string(spec.height) + "\" role=\"img\">\n";
  s += "<title>" + html_escape(spec.title) + "</title>\n";
  s += "<text x=\"" + num(left) + "\" y=\"18\" font-size=\"13\" font-weight=\"bold\">" + html_escape(spec.title) +
       "</text>\n";
  s += "<rect x=\"" + num(left) + "\" y=\"" + num(top) + "\" width=\"" + num(pw) + "\" height=\"" + num(ph) +
       "\" fill=\"none\" stroke=\"#999\"/>\n";
  for (const double t : nice_ticks(lo, hi, 5)) {
    s += "<line x1=\"" + num(left) + "\" x2=\"" + num(left + pw) + "\" y1=\"" + num(py(t)) + "\" y2=\"" + num(py(t)) +
         "\" stroke=\"#ddd\"/>\n";
    s += "<text x=\"" + num(left - 4) + "\" y=\"" + num(py(t) + 4) + "\" font-size=\"11\" text-anchor=\"end\">" +
         label(t) + "</text>\n";
  }
  for (const double t : nice_ticks(0, x_hi, 8))
    s += "<text x=\"" + num(px(t)) + "\" y=\"" + num(top + ph + 14) + "\" font-size=\"11\" text-anchor=\"middle\">" +
         label(t) + "</text>\n";
  s += "<text x=\"" + num(left + pw / 2) + "\" y=\"" + num(spec.height - 6.0) +
       "\" font-size=\"11\" text-anchor=\"middle\">" + html_escape(spec.x_label) + "</text>\n";
  s += "<text x=\"12\" y=\"" + num(top + ph / 2) + "\" font-size=\"11\" text-anchor=\"middle\" transform=\"rotate(-90 12 " +
       num(top + ph / 2) + ")\">" + html_escape(spec.y_label) + "</text>\n";
  for (std::size_t k = 0; k < lines.size(); ++k) {
    const PlotLine& line = lines[k];
    std::string points;
    const auto flush = [&] {
      if (!points.empty())
        s += "<polyline fill=\"none\" stroke=\"" + html_escape(line.colour) + "\" stroke-width=\"1.3\" points=\"" +
             points + "\"/>\n";
      points.clear();
    };
    for (std::size_t i = 0; i < line.y.size(); ++i) {
      if (!std::isfinite(line.y[i])) {
        flush();
        continue;
      }
      points += (points.empty() ? "" : " ") + num(px(static_cast<double>(i))) + "," + num(py(line.y[i]));
    }
    flush();
    const double lx = left + pw + 12, ly = top + 10 + 14 * static_cast<double>(k);
    s += "<line x1=\"" + num(lx) + "\" x2=\"" + num(lx + 18) + "\" y1=\"" + num(ly - 4) + "\" y2=\"" + num(ly - 4) +
         "\" stroke=\"" + html_escape(line.colour) + "\" stroke-width=\"2\"/>\n";
    s += "<text x=\"" + num(lx + 22) + "\" y=\"" + num(ly) + "\" font-size=\"11\">" + html_escape(line.name) +
         "</text>\n";
  }
  s += "</svg>\n";
  return s;
}

}  // namespace finst::cli
