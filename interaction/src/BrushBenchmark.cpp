// The brush timing of issue 4 (< 2 ms per evaluation over 1 M vertices on one
// core) as a benchmark, not a timed test: test machines are shared and noisy.
#include <algorithm>
#include <chrono>
#include <cmath>

#include "interaction/Brush.hpp"
#include "scene/Check.hpp"

namespace thinvol::interaction {

double measureBrushMilliseconds(std::size_t vertices, int repeats) {
  CHECK(repeats > 0);
  // A panel about 1 m wide in mm (spec §2 units), as a user holds it.
  const double width = 1000.0;
  const std::size_t side =
      std::max<std::size_t>(2, std::size_t(std::llround(std::sqrt(double(vertices)))));
  std::vector<glm::dvec3> flat;
  flat.reserve(side * side);
  for (std::size_t j = 0; j < side; ++j)
    for (std::size_t i = 0; i < side; ++i)
      flat.emplace_back(width * double(i) / double(side - 1), width * double(j) / double(side - 1),
                        0.0);
  BrushIndex index(flat);

  // The default 2.5° cone (spec §4) from 500 mm, a little off the vertical
  // like a hand-held controller, aimed near the centre of the panel.
  BrushShape shape;
  std::vector<double> ms;
  ms.reserve(std::size_t(repeats));
  std::size_t sink = 0;
  for (int r = 0; r < repeats; ++r) {
    // Move the aim a little per run so that no run is served from a cache
    // the previous one warmed more than a real stroke would.
    double shift = 5.0 * double(r % 20);
    PointerRay ray{{440.0 + shift, 470.0, 500.0}, {60.0, 30.0 + shift * 0.1, -500.0}};
    auto t0 = std::chrono::steady_clock::now();
    auto w = index.evaluate(ray, shape);
    auto t1 = std::chrono::steady_clock::now();
    sink += w.size();
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  CHECK(sink > 0);  // the brush must have hit the panel, or the timing means nothing
  std::nth_element(ms.begin(), ms.begin() + ms.size() / 2, ms.end());
  return ms[ms.size() / 2];
}

}  // namespace thinvol::interaction
