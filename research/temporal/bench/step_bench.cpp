// Cost of one recogniser step per candidate path, plain C++ -O2 (no Eigen), double precision:
// the paper's 3-25-4 MLP, a GRU (I inputs, H hidden, 4 classes, input skip), and a causal TCN step
// (K = 3, dilations 1, 3, 9, 27, C channels, ring buffers of the last 81 layer outputs).
// Reference only: ratios between rows matter, not the absolute ns on a shared machine.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

static double sink = 0;

struct Mlp {
  int I, H, C; std::vector<double> W1, b1, W2, b2;
  Mlp(int i, int h, int c, std::mt19937& g) : I(i), H(h), C(c), W1(i*h), b1(h), W2(h*c), b2(c) {
    std::uniform_real_distribution<double> u(-.5, .5); for (auto* v : {&W1, &b1, &W2, &b2}) for (auto& x : *v) x = u(g); }
  void step(const double* x, double* out) const {
    double h[64]; for (int j = 0; j < H; ++j) { double a = b1[j]; for (int i = 0; i < I; ++i) a += x[i]*W1[i*H+j]; h[j] = std::tanh(a); }
    double m = -1e300; for (int c = 0; c < C; ++c) { double a = b2[c]; for (int j = 0; j < H; ++j) a += h[j]*W2[j*C+c]; out[c] = a; m = a > m ? a : m; }
    double s = 0; for (int c = 0; c < C; ++c) { out[c] = std::exp(out[c]-m); s += out[c]; } for (int c = 0; c < C; ++c) out[c] /= s; }
};

struct Gru {
  int I, H, C; std::vector<double> W, U, b, bu, Wo, Vo, bo;
  Gru(int i, int h, int c, std::mt19937& g) : I(i), H(h), C(c), W(i*3*h), U(h*3*h), b(3*h), bu(3*h), Wo(h*c), Vo(i*c), bo(c) {
    std::uniform_real_distribution<double> u(-.3, .3); for (auto* v : {&W, &U, &b, &bu, &Wo, &Vo, &bo}) for (auto& x : *v) x = u(g); }
  void step(const double* x, double* h, double* out) const {
    double gx[192], gh[192];
    for (int j = 0; j < 3*H; ++j) { double a = b[j], e = bu[j]; for (int i = 0; i < I; ++i) a += x[i]*W[i*3*H+j];
      for (int k = 0; k < H; ++k) e += h[k]*U[k*3*H+j]; gx[j] = a; gh[j] = e; }
    for (int j = 0; j < H; ++j) { double z = 1/(1+std::exp(-(gx[j]+gh[j]))), r = 1/(1+std::exp(-(gx[H+j]+gh[H+j])));
      double n = std::tanh(gx[2*H+j] + r*gh[2*H+j]); h[j] = (1-z)*n + z*h[j]; }
    double m = -1e300; for (int c = 0; c < C; ++c) { double a = bo[c]; for (int j = 0; j < H; ++j) a += h[j]*Wo[j*C+c];
      for (int i = 0; i < I; ++i) a += x[i]*Vo[i*C+c]; out[c] = a; m = a > m ? a : m; }
    double s = 0; for (int c = 0; c < C; ++c) { out[c] = std::exp(out[c]-m); s += out[c]; } for (int c = 0; c < C; ++c) out[c] /= s; }
};

struct Tcn {  // one new output per step; each layer keeps a ring of its last 128 outputs
  int I, Ch, C; static constexpr int K = 3, L = 4, R = 128; int d[L] = {1, 3, 9, 27};
  std::vector<double> W[L], b[L], Wo, Vo, bo; std::vector<double> ring[L + 1]; int pos = 0;
  Tcn(int i, int ch, int c, std::mt19937& g) : I(i), Ch(ch), C(c), Wo(ch*c), Vo(i*c), bo(c) {
    std::uniform_real_distribution<double> u(-.3, .3);
    for (int l = 0; l < L; ++l) { int cin = l ? ch : i; W[l].resize(K*cin*ch); b[l].resize(ch); for (auto& x : W[l]) x = u(g); for (auto& x : b[l]) x = u(g); }
    for (auto* v : {&Wo, &Vo, &bo}) for (auto& x : *v) x = u(g);
    for (int l = 0; l <= L; ++l) ring[l].assign(R * (l ? ch : i), 0.0); }
  void step(const double* x, double* out) {
    pos = (pos + 1) % R; for (int i = 0; i < I; ++i) ring[0][pos*I+i] = x[i];
    for (int l = 0; l < L; ++l) { int cin = l ? Ch : I; double* o = &ring[l+1][pos*Ch];
      for (int c = 0; c < Ch; ++c) o[c] = b[l][c];
      for (int k = 0; k < K; ++k) { const double* a = &ring[l][((pos - k*d[l] + R) % R) * cin];
        for (int i = 0; i < cin; ++i) for (int c = 0; c < Ch; ++c) o[c] += a[i]*W[l][(k*cin+i)*Ch+c]; }
      for (int c = 0; c < Ch; ++c) o[c] = o[c] > 0 ? o[c] : 0; }
    const double* a = &ring[L][pos*Ch]; double m = -1e300;
    for (int c = 0; c < C; ++c) { double v = bo[c]; for (int j = 0; j < Ch; ++j) v += a[j]*Wo[j*C+c]; for (int i = 0; i < I; ++i) v += x[i]*Vo[i*C+c]; out[c] = v; m = v > m ? v : m; }
    double s = 0; for (int c = 0; c < C; ++c) { out[c] = std::exp(out[c]-m); s += out[c]; } for (int c = 0; c < C; ++c) out[c] /= s; }
};

template <class F> double ns_per_call(F&& f) {
  const int n = 200000; double best = 1e30;
  for (int rep = 0; rep < 5; ++rep) {
    auto t0 = std::chrono::steady_clock::now(); for (int k = 0; k < n; ++k) f(k);
    double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / n; best = ns < best ? ns : best; }
  return best;
}

int main() {
  std::mt19937 g(1); double x[8][5], out[4];
  std::uniform_real_distribution<double> u(-1, 1); for (auto& r : x) for (auto& v : r) v = u(g);
  Mlp mlp(3, 25, 4, g), mlpm(5, 25, 4, g);
  std::printf("%-26s %8s\n", "model (8 candidates/step)", "ns/step");
  std::printf("%-26s %8.0f\n", "mlp 3-25-4", ns_per_call([&](int k) { for (int c = 0; c < 8; ++c) { x[c][0] += 1e-9*k; mlp.step(x[c], out); sink += out[0]; } }));
  std::printf("%-26s %8.0f\n", "mlp 5-25-4 (memory)", ns_per_call([&](int k) { for (int c = 0; c < 8; ++c) { x[c][0] += 1e-9*k; mlpm.step(x[c], out); sink += out[0]; } }));
  for (int H : {8, 16, 32}) for (int I : {3, 5}) {
    Gru gru(I, H, 4, g); std::vector<std::vector<double>> h(8, std::vector<double>(H, 0.0));
    char name[64]; std::snprintf(name, sizeof name, "gru I=%d H=%d", I, H);
    std::printf("%-26s %8.0f\n", name, ns_per_call([&](int k) { for (int c = 0; c < 8; ++c) { x[c][0] += 1e-9*k; gru.step(x[c], h[c].data(), out); sink += out[0]; } }));
  }
  for (int ch : {8, 16}) {
    std::vector<Tcn> t; for (int c = 0; c < 8; ++c) t.emplace_back(3, ch, 4, g);
    char name[64]; std::snprintf(name, sizeof name, "tcn C=%d (RF 81)", ch);
    std::printf("%-26s %8.0f\n", name, ns_per_call([&](int k) { for (int c = 0; c < 8; ++c) { x[c][0] += 1e-9*k; t[c].step(x[c], out); sink += out[0]; } }));
  }
  std::printf("(sink %g)\n", sink);
}
