// Plane geometry for minisim: a 2-D vector and angle helpers in degrees, in
// rcssserver's convention (x to the right team's goal, y downwards, angles
// measured from +x towards +y).
#ifndef KICKOFF_SIM_COMMON_GEOM_H_
#define KICKOFF_SIM_COMMON_GEOM_H_

#include <cmath>

namespace kickoff::sim {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDeg = kPi / 180.0;

// Maps an angle in degrees into (-180, 180].
inline double NormalizeAngle(double a) {
  a = std::fmod(a, 360.0);
  if (a > 180.0) {
    a -= 360.0;
  } else if (a <= -180.0) {
    a += 360.0;
  }
  return a;
}

struct Vec2 {
  double x = 0;
  double y = 0;

  constexpr Vec2() = default;
  constexpr Vec2(double x_, double y_) : x(x_), y(y_) {}
  static Vec2 Polar(double r, double deg) {
    return {r * std::cos(deg * kDeg), r * std::sin(deg * kDeg)};
  }

  Vec2 operator+(Vec2 o) const { return {x + o.x, y + o.y}; }
  Vec2 operator-(Vec2 o) const { return {x - o.x, y - o.y}; }
  Vec2 operator*(double k) const { return {x * k, y * k}; }
  Vec2 operator/(double k) const { return {x / k, y / k}; }
  Vec2 operator-() const { return {-x, -y}; }
  Vec2& operator+=(Vec2 o) {
    x += o.x;
    y += o.y;
    return *this;
  }
  Vec2& operator-=(Vec2 o) {
    x -= o.x;
    y -= o.y;
    return *this;
  }
  Vec2& operator*=(double k) {
    x *= k;
    y *= k;
    return *this;
  }

  double Length() const { return std::hypot(x, y); }
  double Length2() const { return x * x + y * y; }
  // Direction in degrees, 0 for the zero vector.
  double Dir() const { return (x == 0 && y == 0) ? 0.0 : std::atan2(y, x) / kDeg; }
  double Dist(Vec2 o) const { return (*this - o).Length(); }
  Vec2 Normalized() const {
    double l = Length();
    return l > 0 ? *this / l : Vec2{};
  }
  // Same direction, length at most max_len.
  Vec2 Clamped(double max_len) const {
    double l = Length();
    return l > max_len ? *this * (max_len / l) : *this;
  }
};

}  // namespace kickoff::sim

#endif  // KICKOFF_SIM_COMMON_GEOM_H_
