// Remeshing of the marker chain (insert above h_max, drop below h_min). New markers are placed by
// label on the material curve (MarkerPlacer) or on GSL's periodic cubic spline in s (cumulative
// chord length) of X − L s/S and of Y; labels, where the chain has them, go along.
#include "interface/remesh.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "interface/material_curve.hpp"

namespace granmix {

namespace {
double dist(double x0, double y0, double x1, double y1) { return std::hypot(x1 - x0, y1 - y0); }

// A chain with c's period, time and label span and no markers.
InterfaceCurve empty_like(const InterfaceCurve& c) {
  InterfaceCurve out;
  out.L = c.L;
  out.time = c.time;
  out.label_span = c.label_span;
  return out;
}

// Greedy pass: keep a marker only if it is ≥ h_min from the last kept one (and from the closure).
InterfaceCurve drop_short(const InterfaceCurve& c, double h_min, std::size_t* dropped) {
  const std::size_t n = c.size();
  std::vector<std::size_t> keep{0};
  for (std::size_t j = 1; j < n; ++j)
    if (dist(c.X[keep.back()], c.Y[keep.back()], c.X[j], c.Y[j]) >= h_min) keep.push_back(j);
  while (keep.size() > 3 && dist(c.X[keep.back()], c.Y[keep.back()], c.X[0] + c.L, c.Y[0]) < h_min)
    keep.pop_back();
  InterfaceCurve out = empty_like(c);
  const bool labelled = c.label.size() == n;
  for (std::size_t j : keep) {
    out.X.push_back(c.X[j]);
    out.Y.push_back(c.Y[j]);
    if (labelled) out.label.push_back(c.label[j]);
  }
  *dropped += n - keep.size();
  return out;
}

// The label at the end of segment i (the first marker's, one span on, for the closing segment).
double end_label(const InterfaceCurve& c, std::size_t i) {
  return i + 1 < c.size() ? c.label[i + 1] : c.label[0] + c.label_span;
}

// Markers per segment after subdivision (1: left as it is); throws past max_markers.
std::vector<std::size_t> segment_pieces(const InterfaceCurve& c, double h_max, int max_markers,
                                        MarkerPlacer* placer, std::size_t* total) {
  const std::size_t n = c.size();
  std::vector<std::size_t> pieces(n, 1);
  *total = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double h = segment_length(c, i);
    if (h > h_max && placer && !placer->resolvable(c.label[i], end_label(c, i))) {
      placer->mark_unresolved(c.label[i], end_label(c, i));  // a gap at round-off: record it
    } else if (h > h_max) {
      pieces[i] = static_cast<std::size_t>(std::ceil(h / h_max));
    }
    *total += pieces[i];
    if (*total > static_cast<std::size_t>(max_markers))
      throw MarkerCapError("remeshing needs more than max_markers = " + std::to_string(max_markers) +
                           " markers at t = " + std::to_string(c.time) +
                           " s (raise [model] max_markers or h_max)");
  }
  return pieces;
}

// The new markers the placer is to put on the material curve: their labels and their slots in
// `out`, and per split segment of c its index.
struct PendingMarkers {
  std::vector<double> labels;
  std::vector<std::size_t> slots;
  std::vector<std::size_t> segments;
};

// Put the pending markers where the placer finds them. Each split segment's new markers must
// land between its ends: every piece shorter than the old chord h and the pieces together ≤ 2h
// (a corner at a hyperbolic point within one segment gives ≈ 1.2–1.7h). A marker advected from
// an earlier state to elsewhere on the curve stands for a material point whose place along the
// curve is not computable at these tolerances (it passed a hyperbolic point with a delay ∝ ln of
// its distance from the separatrix, and that distance is below the markers' drift). Such a
// segment is left as it is and never split again.
InterfaceCurve place_by_label(const InterfaceCurve& c, InterfaceCurve out, const std::vector<std::size_t>& pieces,
                              const PendingMarkers& pending, MarkerPlacer* placer, RemeshStats* st) {
  std::vector<double> x, y, e;
  placer->place(c, pending.labels, &x, &y, &e);
  const auto& slots = pending.slots;
  for (std::size_t q = 0; q < slots.size(); ++q) {
    out.X[slots[q]] = x[q];
    out.Y[slots[q]] = y[q];
  }
  std::vector<char> keep(out.size(), 1);
  std::size_t q = 0;
  for (std::size_t i : pending.segments) {
    const std::size_t j0 = slots[q] - 1, np = pieces[i] - 1;  // out index of the segment's start
    const double h = segment_length(c, i);
    bool ok = true;
    double sum = 0;
    for (std::size_t m = 0; m < np + 1 && ok; ++m) {
      const std::size_t u = j0 + m, v = j0 + m + 1;
      const bool closes = v == out.size();
      const double xv = closes ? out.X[0] + out.L : out.X[v], yv = closes ? out.Y[0] : out.Y[v];
      const double piece = std::hypot(xv - out.X[u], yv - out.Y[u]);
      sum += piece;
      ok = piece <= h && sum <= 2 * h;
    }
    for (std::size_t m = 0; m < np; ++m, ++q) {
      if (ok) {
        st->max_estimate = std::max(st->max_estimate, e[q]);
      } else {
        keep[slots[q]] = 0;
      }
    }
    if (!ok) {
      placer->mark_unresolved(c.label[i], end_label(c, i));
      placer->count_rejected(static_cast<long>(np));
      st->inserted -= np;
    }
  }
  InterfaceCurve kept = empty_like(out);
  for (std::size_t j = 0; j < out.size(); ++j)
    if (keep[j]) {
      kept.X.push_back(out.X[j]);
      kept.Y.push_back(out.Y[j]);
      kept.label.push_back(out.label[j]);
    }
  return kept;
}

// Subdivide every segment longer than h_max: by label on the material curve (placer), else on
// the spline through `c`.
InterfaceCurve insert_long(const InterfaceCurve& c, double h_max, int max_markers, MarkerPlacer* placer,
                           RemeshStats* st) {
  const std::size_t n = c.size();
  const bool labelled = c.label.size() == n && c.label_span > 0;
  if (placer && !labelled) throw std::invalid_argument("remesh: placing by label needs labels");
  std::size_t total = 0;
  const std::vector<std::size_t> pieces = segment_pieces(c, h_max, max_markers, placer, &total);
  if (total == n) return c;
  InterfaceCurve out = empty_like(c);
  out.X.reserve(total);
  out.Y.reserve(total);
  if (labelled) out.label.reserve(total);
  PendingMarkers pending;
  std::unique_ptr<PeriodicSpline> sp;
  std::vector<double> chord;  // s_i, for the spline's error estimate
  if (!placer) {
    sp = std::make_unique<PeriodicSpline>(c);
    chord.resize(n);
    for (std::size_t i = 0; i < n; ++i) chord[i] = sp->s(i);
  }
  for (std::size_t i = 0; i < n; ++i) {
    out.X.push_back(c.X[i]);
    out.Y.push_back(c.Y[i]);
    if (labelled) out.label.push_back(c.label[i]);
    const double a0 = labelled ? c.label[i] : 0.0;
    const double a1 = labelled ? end_label(c, i) : 0.0;
    if (placer && pieces[i] > 1) pending.segments.push_back(i);
    for (std::size_t m = 1; m < pieces[i]; ++m) {
      const double f = static_cast<double>(m) / static_cast<double>(pieces[i]);
      if (placer) {
        pending.labels.push_back(a0 + (a1 - a0) * f);
        pending.slots.push_back(out.X.size());
        out.X.push_back(0.0);
        out.Y.push_back(0.0);
        out.label.push_back(pending.labels.back());
        continue;
      }
      const double s0 = sp->s(i), s1 = sp->s(i + 1), s = s0 + (s1 - s0) * f;
      double x, y;
      sp->eval(s, &x, &y);
      out.X.push_back(x);
      out.Y.push_back(y);
      if (labelled) out.label.push_back(a0 + (a1 - a0) * f);
      st->max_estimate = std::max(st->max_estimate, interpolate_chain(c, chord, sp->total(), s).estimate);
    }
    st->inserted += pieces[i] - 1;
  }
  if (placer) return place_by_label(c, std::move(out), pieces, pending, placer, st);
  return out;
}
}  // namespace

bool needs_remesh(const InterfaceCurve& c, const RemeshOptions& o, const MarkerPlacer* placer) {
  const bool labelled = placer && c.label.size() == c.size();
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double h = segment_length(c, i);
    if (h < o.h_min) return true;
    if (h > o.h_max && !(labelled && !placer->resolvable(c.label[i], end_label(c, i)))) return true;
  }
  return false;
}

InterfaceCurve remesh(const InterfaceCurve& c, const RemeshOptions& o, RemeshStats* stats,
                      MarkerPlacer* placer) {
  if (!(o.h_max > 0) || !(o.h_min > 0) || o.h_min > o.h_max / 3)
    throw std::invalid_argument("remesh: need 0 < h_min <= h_max/3 (h_min = " + std::to_string(o.h_min) +
                                ", h_max = " + std::to_string(o.h_max) + ")");
  if (c.size() < 3) throw std::invalid_argument("remesh: need at least 3 markers");
  RemeshStats st;
  InterfaceCurve cur = c;
  // Dropping can open long segments and spline insertion can (rarely, in tight curls) leave a
  // chord above h_max, so alternate until the chain is within bounds; 8 rounds is ample.
  for (int round = 0; round < 8 && needs_remesh(cur, o, placer); ++round) {
    cur = drop_short(cur, o.h_min, &st.dropped);
    cur = insert_long(cur, o.h_max, o.max_markers, placer, &st);
  }
  if (stats) *stats = st;
  return cur;
}

}  // namespace granmix
