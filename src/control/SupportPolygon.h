#pragma once
// Support polygons on the ground plane: the convex hull of the contact points and how far
// inside it a point (the centre of mass's projection) lies. Used by the decision layer's
// reach safety check.
#include <Eigen/Dense>
#include <vector>

namespace crawlsim {

using Point2 = Eigen::Vector2d;

// Convex hull, counter-clockwise, without collinear points (Andrew's monotone chain).
// One or two points give a degenerate hull of that many points.
std::vector<Point2> calcConvexHull(std::vector<Point2> points);

// Signed distance from p to the boundary of a convex polygon given counter-clockwise:
// > 0 inside (distance to the nearest edge), < 0 outside (minus the distance to the
// polygon). A degenerate hull (a point, a segment) has no inside: minus the distance.
double calcSupportMargin(const std::vector<Point2>& hull, const Point2& p);

}  // namespace crawlsim
