#include "tools/shpass/envlight.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>

#include "pipeline/dominantlight.h"
#include "pipeline/relight.h"
#include "ptc/ptccamera.h"
#include "shadeops/sh/envmap.h"
#include "shadeops/sh/projection.h"

namespace shl::shpass {

namespace {

Expected<EnvironmentLighting> Compute(const PassFile& f, const Light& l) {
  LightSpec spec;
  spec.kind = l.source == Light::Source::LatLong ? LightSpec::Kind::Environment : LightSpec::Kind::Coefficients;
  spec.path = l.map;
  spec.rotationDegrees = l.rotation;
  spec.traceSun = l.traceSun != Light::SunTrace::Off;
  spec.sunMinShare = l.traceSun == Light::SunTrace::Auto ? kDominantLightShare : 0;
  spec.sunConeDegrees = l.sunCone;
  auto layout = ParseLatLongLayout(l.layout);
  if (!layout) return layout.status();
  auto window = ParseShWindow(l.window);
  if (!window) return window.status();
  // The frame of RenderSH's coefficients: its camera, the scene's.
  const DMat4 worldToCamera =
      PtcCamera::LookAt(DVec3(f.lookFrom), DVec3(f.lookAt), DVec3(f.up), f.fov, f.width, f.height).worldToEye;
  auto basis = MakeRelightBasis({spec}, kBakeBands, Mat3(DMat3(worldToCamera)), l.mapUp == "y" ? MapUp::Y : MapUp::Z,
                                *layout, *window);
  if (!basis) return basis.status();
  EnvironmentLighting out;
  out.coefficients = basis->environment;
  if (!basis->sunShares.empty()) out.sunShare = basis->sunShares.front();
  for (const RelightBasis::TracedLight& t : basis->traced) {
    const std::vector<Vec3> towards = t.samples.empty() ? std::vector<Vec3>{t.direction} : t.samples;
    // Samples are texel centres drawn in proportion to the excess, so a
    // sun a few texels wide repeats them (sunrise: 16 samples over 6
    // texels): one light per direction with the shares summed casts the
    // same shadow with fewer rays.
    for (const Vec3& d : towards) {
      auto same = std::find_if(out.sun.begin(), out.sun.end(), [&](const EnvironmentLighting::SunSample& s) { return s.towards == d; });
      if (same == out.sun.end()) same = out.sun.insert(out.sun.end(), {d, Vec3(0.0f)});
      same->irradiance += t.intensity / float(towards.size());
    }
  }
  return out;
}

// The lighting is computed in a child process: reading a map loads the
// image module (OpenImageIO) and the map, tens of MB that would stay in
// shpass' resident set, and Linux counts a spawned job's peak memory from
// the fork, so every job after it would report at least that (thesis tables
// 6.1 and 6.3 report the jobs' peak memory). The child sends the floats, or
// the error message, through a pipe.
// n bytes through read or write, resumed after partial transfers and signals.
template <typename Transfer, typename Bytes>
bool Whole(Transfer transfer, int fd, Bytes* p, size_t n) {
  while (n > 0) {
    const ssize_t k = transfer(fd, p, n);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    p += k, n -= size_t(k);
  }
  return true;
}
bool WriteAll(int fd, const void* data, size_t n) { return Whole(::write, fd, static_cast<const char*>(data), n); }
bool ReadAll(int fd, void* data, size_t n) { return Whole(::read, fd, static_cast<char*>(data), n); }

}  // namespace

Expected<EnvironmentLighting> LightFromEnvironment(const PassFile& f, const Light& l) {
  int fds[2];
  if (pipe(fds) != 0) return Compute(f, l);
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]), close(fds[1]);
    return Compute(f, l);
  }
  if (pid == 0) {
    close(fds[0]);
    // Layout: ok flag; then counts, the sun's share and floats, or the message's length and bytes.
    const Expected<EnvironmentLighting> lighting = Compute(f, l);
    const uint32_t ok = lighting.has_value();
    bool sent = WriteAll(fds[1], &ok, sizeof ok);
    if (ok) {
      const uint32_t counts[2] = {uint32_t(lighting->coefficients.size()), uint32_t(lighting->sun.size())};
      sent = sent && WriteAll(fds[1], counts, sizeof counts) && WriteAll(fds[1], &lighting->sunShare, sizeof(double)) &&
             WriteAll(fds[1], lighting->coefficients.data(), counts[0] * sizeof(Vec3)) &&
             WriteAll(fds[1], lighting->sun.data(), counts[1] * sizeof(EnvironmentLighting::SunSample));
    } else {
      const std::string m = lighting.message();
      const uint32_t n = uint32_t(m.size());
      sent = sent && WriteAll(fds[1], &n, sizeof n) && WriteAll(fds[1], m.data(), n);
    }
    _exit(sent ? 0 : 1);
  }
  close(fds[1]);
  EnvironmentLighting out;
  uint32_t ok = 0, counts[2] = {0, 0};
  std::string message;
  bool received = ReadAll(fds[0], &ok, sizeof ok);
  if (received && ok) {
    received = ReadAll(fds[0], counts, sizeof counts) && ReadAll(fds[0], &out.sunShare, sizeof(double)) &&
               counts[0] <= 4096 && counts[1] <= 4096;
    if (received) {
      out.coefficients.resize(counts[0]);
      out.sun.resize(counts[1]);
      received = ReadAll(fds[0], out.coefficients.data(), counts[0] * sizeof(Vec3)) &&
                 ReadAll(fds[0], out.sun.data(), counts[1] * sizeof(EnvironmentLighting::SunSample));
    }
  } else if (received) {
    uint32_t n = 0;
    received = ReadAll(fds[0], &n, sizeof n) && n < (1u << 20);
    if (received) {
      message.resize(n);
      received = ReadAll(fds[0], message.data(), n);
    }
  }
  close(fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!received || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return MakeError(l.map + ": reading the light failed (its process ended abnormally)");
  if (!ok) return MakeError(message);
  return out;
}

}  // namespace shl::shpass
