// PCA benchmark: 2000 samples × 10000 dims of low-rank + noise data, block-
// merged (blockSize 1000 and 500) against direct Turk–Pentland and SVD.
// Each variant runs in a forked child so its peak RSS (VmHWM) is its own;
// the child streams its model back through a pipe for the agreement check.
//
// Run from a release build pinned to one core:
//   taskset -c 0 build-release/bench/bench_pca [samples dims]
#include "hierface/stats/pca.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <vector>

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr int kRank = 50;
constexpr double kNoise = 0.002;
constexpr std::uint64_t kSeed = 20240601;
constexpr int kChunk = 100;  // columns generated at a time for the block variants

struct Problem {
    int dims, samples;
    MatrixXd basis;  // D × kRank orthonormal
    VectorXd mean;
};

Problem makeProblem(int dims, int samples)
{
    std::mt19937_64 rng(kSeed);
    std::normal_distribution<double> normal;
    MatrixXd g(dims, kRank);
    for (Eigen::Index i = 0; i < g.size(); ++i) g.data()[i] = normal(rng);
    Eigen::HouseholderQR<MatrixXd> qr(g);
    Problem p{dims, samples, qr.householderQ() * MatrixXd::Identity(dims, kRank),
              VectorXd(dims)};
    for (int i = 0; i < dims; ++i) p.mean(i) = 5.0 * normal(rng);
    return p;
}

// Columns [first, first + out.cols()) of the data set; column j depends only
// on (seed, j), so any chunking reproduces the same matrix.
void generate(const Problem& p, int first, MatrixXd& out)
{
    std::normal_distribution<double> normal;
    VectorXd z(kRank);
    for (Eigen::Index c = 0; c < out.cols(); ++c) {
        std::mt19937_64 rng(kSeed * 7919 + static_cast<std::uint64_t>(first + c));
        for (int i = 0; i < kRank; ++i) z(i) = normal(rng) * 3.0 / (1.0 + i);
        out.col(c) = p.mean + p.basis * z;
        for (int i = 0; i < p.dims; ++i) out(i, c) += kNoise * normal(rng);
    }
}

long vmHwmKb()
{
    std::ifstream in("/proc/self/status");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("VmHWM:", 0) == 0) return std::strtol(line.c_str() + 6, nullptr, 10);
    return -1;
}

double now()
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

struct Outcome {
    double fitSeconds = 0.0;
    long hwmKb = 0;
    double totalVariance = 0.0, keptEnergy = 0.0;
    VectorXd eigenvalues;
    MatrixXd basis;
};

void writeAll(int fd, const void* data, size_t bytes)
{
    const char* p = static_cast<const char*>(data);
    while (bytes > 0) {
        const ssize_t w = ::write(fd, p, bytes);
        if (w <= 0) std::_Exit(3);
        p += w;
        bytes -= static_cast<size_t>(w);
    }
}

bool readAll(int fd, void* data, size_t bytes)
{
    char* p = static_cast<char*>(data);
    while (bytes > 0) {
        const ssize_t r = ::read(fd, p, bytes);
        if (r <= 0) return false;
        p += r;
        bytes -= static_cast<size_t>(r);
    }
    return true;
}

enum class Variant { Baseline, Block, TurkPentland, Svd };

hf::stats::PcaModel runVariant(const Problem& p, Variant v, int blockSize, double workingEnergy,
                               double& fitSeconds)
{
    hf::stats::PcaOptions o;  // energy 0.98, working model capped at blockSize
    o.blockSize = blockSize;
    o.workingEnergy = workingEnergy;
    if (v == Variant::Block) {
        hf::stats::BlockPcaBuilder builder(p.dims, o);
        MatrixXd chunk(p.dims, kChunk);
        for (int first = 0; first < p.samples; first += kChunk) {
            const int n = std::min(kChunk, p.samples - first);
            chunk.resize(p.dims, n);
            generate(p, first, chunk);
            const double t0 = now();
            builder.add(chunk);
            fitSeconds += now() - t0;
        }
        chunk.resize(0, 0);
        const double t0 = now();
        hf::stats::PcaModel m = builder.finish();
        fitSeconds += now() - t0;
        return m;
    }
    MatrixXd data(p.dims, p.samples);
    generate(p, 0, data);
    const double t0 = now();
    hf::stats::PcaModel m = v == Variant::Svd ? hf::stats::fitPcaSvd(data, o)
                                              : hf::stats::fitPcaTurkPentland(data, o);
    fitSeconds = now() - t0;
    return m;
}

bool runInChild(const Problem& p, Variant v, int blockSize, double workingEnergy, Outcome& out)
{
    int fds[2];
    if (::pipe(fds) != 0) return false;
    std::fflush(stdout);
    const pid_t pid = ::fork();
    if (pid < 0) return false;
    if (pid == 0) {
        ::close(fds[0]);
        double seconds = 0.0;
        long header[2] = {0, 0};
        double values[3] = {0, 0, 0};
        hf::stats::PcaModel m;
        if (v != Variant::Baseline) m = runVariant(p, v, blockSize, workingEnergy, seconds);
        header[0] = m.modes();
        header[1] = vmHwmKb();
        values[0] = seconds;
        values[1] = m.totalVariance();
        values[2] = v == Variant::Baseline ? 0.0 : m.keptEnergy();
        writeAll(fds[1], header, sizeof header);
        writeAll(fds[1], values, sizeof values);
        writeAll(fds[1], m.eigenvalues().data(), sizeof(double) * m.eigenvalues().size());
        writeAll(fds[1], m.basis().data(), sizeof(double) * m.basis().size());
        ::close(fds[1]);
        std::_Exit(0);
    }
    ::close(fds[1]);
    long header[2];
    double values[3];
    bool ok = readAll(fds[0], header, sizeof header) && readAll(fds[0], values, sizeof values);
    if (ok) {
        out.hwmKb = header[1];
        out.fitSeconds = values[0];
        out.totalVariance = values[1];
        out.keptEnergy = values[2];
        out.eigenvalues.resize(header[0]);
        out.basis.resize(v == Variant::Baseline ? 0 : p.dims, header[0]);
        ok = readAll(fds[0], out.eigenvalues.data(), sizeof(double) * out.eigenvalues.size()) &&
             readAll(fds[0], out.basis.data(), sizeof(double) * out.basis.size());
    }
    ::close(fds[0]);
    int status = 0;
    ::waitpid(pid, &status, 0);
    return ok && WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

// Largest principal-angle sine between the first k columns of u and v.
double maxSine(const MatrixXd& u, const MatrixXd& v, int k)
{
    const MatrixXd r = v.leftCols(k) - u.leftCols(k) * (u.leftCols(k).transpose() * v.leftCols(k));
    Eigen::SelfAdjointEigenSolver<MatrixXd> eig(r.transpose() * r);
    return std::sqrt(std::max(0.0, eig.eigenvalues().maxCoeff()));
}

}  // namespace

int main(int argc, char** argv)
{
    const int samples = argc > 1 ? std::atoi(argv[1]) : 2000;
    const int dims = argc > 2 ? std::atoi(argv[2]) : 10000;
    const Problem p = makeProblem(dims, samples);
    std::printf("PCA benchmark: %d samples x %d dims, rank %d + noise %.3g, energy 0.98\n",
                samples, dims, kRank, kNoise);

    struct Row {
        const char* name;
        Variant v;
        int blockSize;
        double workingEnergy;
        Outcome out;
    };
    std::vector<Row> rows = {{"baseline (no PCA)", Variant::Baseline, 0, 1.0, {}},
                             {"direct SVD", Variant::Svd, 1000, 1.0, {}},
                             {"direct Turk-Pentland", Variant::TurkPentland, 1000, 1.0, {}},
                             {"block-merged, blockSize 1000", Variant::Block, 1000, 1.0, {}},
                             {"block-merged, blockSize 500", Variant::Block, 500, 1.0, {}},
                             {"  same, workingEnergy 0.999", Variant::Block, 500, 0.999, {}}};
    for (Row& r : rows) {
        if (!runInChild(p, r.v, r.blockSize, r.workingEnergy, r.out)) {
            std::fprintf(stderr, "variant '%s' failed\n", r.name);
            return 1;
        }
    }
    const Outcome& ref = rows[1].out;  // direct SVD
    std::printf("%-30s %9s %11s %6s %9s %12s %12s\n", "variant", "fit [s]", "VmHWM [MB]",
                "modes", "kept", "max sin(th)", "eig rel err");
    for (const Row& r : rows) {
        if (r.v == Variant::Baseline) {
            std::printf("%-30s %9s %11.1f\n", r.name, "-", r.out.hwmKb / 1024.0);
            continue;
        }
        const int k = static_cast<int>(std::min(r.out.eigenvalues.size(), ref.eigenvalues.size()));
        const double sine = maxSine(ref.basis, r.out.basis, k);
        const double eigErr = ((r.out.eigenvalues.head(k) - ref.eigenvalues.head(k)).cwiseAbs().array() /
                               ref.eigenvalues.head(k).array())
                                  .maxCoeff();
        std::printf("%-30s %9.2f %11.1f %6d %9.6f %12.3e %12.3e\n", r.name, r.out.fitSeconds,
                    r.out.hwmKb / 1024.0, static_cast<int>(r.out.eigenvalues.size()),
                    r.out.keptEnergy, sine, eigErr);
        if (std::abs(r.out.totalVariance - ref.totalVariance) > 1e-9 * ref.totalVariance)
            std::printf("  total variance differs: %.15g vs %.15g\n", r.out.totalVariance,
                        ref.totalVariance);
    }
    return 0;
}
