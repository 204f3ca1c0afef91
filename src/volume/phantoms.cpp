// Phantom generation: evaluate simple implicit shapes at voxel centres.
#include "volume/phantoms.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "util/error.h"

namespace voltex {
namespace {

Volume blank(std::array<uint32_t, 3> dims, const std::string& name) {
    check_dims({dims[0], dims[1], dims[2]}, name);
    Volume v;
    v.dims = dims;
    v.source = name;
    allocate_samples(v, VoxelType::F32);
    return v;
}

struct Ellipsoid {
    double value;                // added inside
    double a, b, c;              // semi-axes
    double x0, y0, z0;           // centre
    double phi, theta, psi;      // zxz Euler angles, degrees
};

// Modified Shepp-Logan, 3D (see phantoms.h). Columns as in the struct.
constexpr Ellipsoid kSheppLogan[] = {
    {1.0, 0.6900, 0.920, 0.810, 0.00, 0.0000, 0.00, 0, 0, 0},
    {-0.8, 0.6624, 0.874, 0.780, 0.00, -0.0184, 0.00, 0, 0, 0},
    {-0.2, 0.1100, 0.310, 0.220, 0.22, 0.0000, 0.00, -18, 0, 10},
    {-0.2, 0.1600, 0.410, 0.280, -0.22, 0.0000, 0.00, 18, 0, 10},
    {0.1, 0.2100, 0.250, 0.410, 0.00, 0.3500, -0.15, 0, 0, 0},
    {0.1, 0.0460, 0.046, 0.050, 0.00, 0.1000, 0.25, 0, 0, 0},
    {0.1, 0.0460, 0.046, 0.050, 0.00, -0.1000, 0.25, 0, 0, 0},
    {0.1, 0.0460, 0.023, 0.050, -0.08, -0.6050, 0.00, 0, 0, 0},
    {0.1, 0.0230, 0.023, 0.020, 0.00, -0.6060, 0.00, 0, 0, 0},
    {0.1, 0.0230, 0.046, 0.020, 0.06, -0.6050, 0.00, 0, 0, 0},
};

using Mat3 = std::array<std::array<double, 3>, 3>;

// World-to-ellipsoid rotation for zxz Euler angles (phi about z, theta about x, psi about z).
Mat3 euler_zxz(double phi_deg, double theta_deg, double psi_deg) {
    const double k = std::numbers::pi / 180.0;
    const double cf = std::cos(phi_deg * k), sf = std::sin(phi_deg * k);
    const double ct = std::cos(theta_deg * k), st = std::sin(theta_deg * k);
    const double cp = std::cos(psi_deg * k), sp = std::sin(psi_deg * k);
    return {{{cp * cf - ct * sf * sp, cp * sf + ct * cf * sp, sp * st},
             {-sp * cf - ct * sf * cp, -sp * sf + ct * cf * cp, cp * st},
             {st * sf, -st * cf, ct}}};
}

}  // namespace

Volume make_constant_cube(std::array<uint32_t, 3> dims, float value) {
    if (!std::isfinite(value)) throw Error("phantom:constant-cube: value must be finite");
    Volume v = blank(dims, "phantom:constant-cube");
    std::fill(v.f32().begin(), v.f32().end(), value);
    return v;
}

Volume make_spherical_shells(uint32_t n, int shells) {
    const std::string name = "phantom:spherical-shells-" + std::to_string(n);
    if (shells < 1) throw file_error(name, "needs at least one shell");
    Volume v = blank({n, n, n}, name);
    const double centre = n / 2.0;
    const double width = centre / shells;
    std::size_t i = 0;
    std::vector<float>& out = v.f32();
    for (uint32_t z = 0; z < n; ++z) {
        for (uint32_t y = 0; y < n; ++y) {
            for (uint32_t x = 0; x < n; ++x, ++i) {
                const double r = std::hypot(x + 0.5 - centre, y + 0.5 - centre, z + 0.5 - centre);
                const auto s = static_cast<int>(std::floor(r / width));
                out[i] = s < shells ? float(shells - s) / float(shells) : 0.0f;
            }
        }
    }
    return v;
}

Volume make_shepp_logan_3d(uint32_t n) {
    Volume v = blank({n, n, n}, "phantom:shepp-logan-" + std::to_string(n));
    // Voxel centres at ((2i + 1) - n) / n: an integer numerator keeps mirror voxels exactly
    // opposite, so the phantom's symmetric parts stay bit-for-bit symmetric.
    std::vector<double> u(n);
    for (uint32_t i = 0; i < n; ++i) u[i] = (2.0 * i + 1.0 - n) / n;

    struct Prepared {
        Ellipsoid e;
        Mat3 r;
    };
    std::vector<Prepared> shapes;
    for (const Ellipsoid& e : kSheppLogan) shapes.push_back({e, euler_zxz(e.phi, e.theta, e.psi)});

    std::size_t i = 0;
    std::vector<float>& out = v.f32();
    for (uint32_t z = 0; z < n; ++z) {
        for (uint32_t y = 0; y < n; ++y) {
            for (uint32_t x = 0; x < n; ++x, ++i) {
                double sum = 0;
                for (const Prepared& s : shapes) {
                    const double d[3] = {u[x] - s.e.x0, u[y] - s.e.y0, u[z] - s.e.z0};
                    const double axes[3] = {s.e.a, s.e.b, s.e.c};
                    double q = 0;
                    for (int k = 0; k < 3; ++k) {
                        const double t = s.r[k][0] * d[0] + s.r[k][1] * d[1] + s.r[k][2] * d[2];
                        q += (t / axes[k]) * (t / axes[k]);
                    }
                    if (q <= 1.0) sum += s.e.value;
                }
                out[i] = static_cast<float>(std::max(sum, 0.0));
            }
        }
    }
    return v;
}

}  // namespace voltex
