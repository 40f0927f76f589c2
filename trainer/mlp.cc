#include "trainer/mlp.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <random>
#include <sstream>

namespace kickoff::trainer {
namespace {

constexpr const char* kMagic = "kickoff-receiver-model";
constexpr int kFormatVersion = 1;

// Columns of rows of d, standardised by model, as a matrix (features x n).
Mlp::Matrix Gather(const Dataset& d, const std::vector<int64_t>& rows, size_t begin, size_t end) {
  Mlp::Matrix x(d.features, static_cast<Eigen::Index>(end - begin));
  for (size_t i = begin; i < end; ++i) {
    x.col(static_cast<Eigen::Index>(i - begin)) =
        Eigen::Map<const Mlp::Vector>(d.row(rows[i]), d.features);
  }
  return x;
}

void SoftmaxColumns(Mlp::Matrix* z) {
  for (Eigen::Index c = 0; c < z->cols(); ++c) {
    auto col = z->col(c);
    const float m = col.maxCoeff();
    col = (col.array() - m).exp();
    col /= col.sum();
  }
}

// The two best classes of a column.
std::pair<int, int> TopTwo(const Eigen::Ref<const Mlp::Vector>& s) {
  int a = 0, b = 1;
  if (s(b) > s(a)) {
    std::swap(a, b);
  }
  for (int k = 2; k < s.size(); ++k) {
    if (s(k) > s(a)) {
      b = a;
      a = k;
    } else if (s(k) > s(b)) {
      b = k;
    }
  }
  return {a, b};
}

struct Adam {
  std::vector<Mlp::Matrix> mw, vw;
  std::vector<Mlp::Vector> mb, vb;
  int64_t t = 0;
  void Init(const std::vector<Mlp::Matrix>& w, const std::vector<Mlp::Vector>& b) {
    for (size_t l = 0; l < w.size(); ++l) {
      mw.push_back(Mlp::Matrix::Zero(w[l].rows(), w[l].cols()));
      vw.push_back(Mlp::Matrix::Zero(w[l].rows(), w[l].cols()));
      mb.push_back(Mlp::Vector::Zero(b[l].size()));
      vb.push_back(Mlp::Vector::Zero(b[l].size()));
    }
  }
  void Step(double lr, std::vector<Mlp::Matrix>& w, std::vector<Mlp::Vector>& b,
            const std::vector<Mlp::Matrix>& gw, const std::vector<Mlp::Vector>& gb) {
    constexpr float b1 = 0.9f, b2 = 0.999f, eps = 1e-8f;
    ++t;
    const float c1 = 1.0f - static_cast<float>(std::pow(b1, static_cast<double>(t)));
    const float c2 = 1.0f - static_cast<float>(std::pow(b2, static_cast<double>(t)));
    const float step = static_cast<float>(lr) * std::sqrt(c2) / c1;
    for (size_t l = 0; l < w.size(); ++l) {
      mw[l] = b1 * mw[l] + (1 - b1) * gw[l];
      vw[l] = b2 * vw[l] + (1 - b2) * gw[l].cwiseProduct(gw[l]);
      w[l].array() -= step * mw[l].array() / (vw[l].array().sqrt() + eps);
      mb[l] = b1 * mb[l] + (1 - b1) * gb[l];
      vb[l] = b2 * vb[l] + (1 - b2) * gb[l].cwiseProduct(gb[l]);
      b[l].array() -= step * mb[l].array() / (vb[l].array().sqrt() + eps);
    }
  }
};

}  // namespace

Mlp::Mlp(const std::vector<int>& sizes, uint64_t seed) : sizes_(sizes) {
  std::mt19937_64 rng(seed);
  for (size_t l = 0; l + 1 < sizes.size(); ++l) {
    std::normal_distribution<float> n(0.0f, std::sqrt(2.0f / static_cast<float>(sizes[l])));
    Matrix w(sizes[l + 1], sizes[l]);
    for (Eigen::Index c = 0; c < w.cols(); ++c) {
      for (Eigen::Index r = 0; r < w.rows(); ++r) {
        w(r, c) = n(rng);
      }
    }
    w_.push_back(std::move(w));
    b_.push_back(Vector::Zero(sizes[l + 1]));
  }
  mean_ = Vector::Zero(sizes.front());
  scale_ = Vector::Ones(sizes.front());
}

Mlp::Matrix Mlp::Standardise(const Matrix& x) const {
  return (x.colwise() - mean_).array().colwise() * scale_.array();
}

Mlp::Matrix Mlp::Logits(const Matrix& x) const {
  Matrix h = Standardise(x);
  for (size_t l = 0; l < w_.size(); ++l) {
    Matrix z = (w_[l] * h).colwise() + b_[l];
    h = l + 1 < w_.size() ? Matrix(z.cwiseMax(0.0f)) : std::move(z);
  }
  return h;
}

std::array<double, kClasses> Mlp::Predict(const float* features) const {
  Matrix z = Logits(Eigen::Map<const Matrix>(features, sizes_.front(), 1));
  SoftmaxColumns(&z);
  std::array<double, kClasses> p{};
  for (int k = 0; k < kClasses; ++k) {
    p[static_cast<size_t>(k)] = z(k, 0);
  }
  return p;
}

double Mlp::Loss(const Matrix& xs, const std::vector<int>& labels, std::vector<Matrix>* gw,
                 std::vector<Vector>* gb) const {
  const size_t layers = w_.size();
  std::vector<Matrix> acts;  // acts[l] = input of layer l
  acts.reserve(layers + 1);
  acts.push_back(xs);
  for (size_t l = 0; l < layers; ++l) {
    Matrix z = (w_[l] * acts.back()).colwise() + b_[l];
    acts.push_back(l + 1 < layers ? Matrix(z.cwiseMax(0.0f)) : std::move(z));
  }
  Matrix p = acts.back();
  SoftmaxColumns(&p);
  const Eigen::Index n = xs.cols();
  double loss = 0;
  for (Eigen::Index c = 0; c < n; ++c) {
    loss -= std::log(std::max(p(labels[static_cast<size_t>(c)], c), 1e-30f));
  }
  loss /= static_cast<double>(n);
  if (gw == nullptr) {
    return loss;
  }
  gw->resize(layers);
  gb->resize(layers);
  Matrix dz = std::move(p);  // d loss / d logits = (p - onehot) / n
  for (Eigen::Index c = 0; c < n; ++c) {
    dz(labels[static_cast<size_t>(c)], c) -= 1.0f;
  }
  dz /= static_cast<float>(n);
  for (size_t l = layers; l-- > 0;) {
    (*gw)[l].noalias() = dz * acts[l].transpose();
    (*gb)[l] = dz.rowwise().sum();
    if (l > 0) {
      Matrix dh = w_[l].transpose() * dz;
      dz = (acts[l].array() > 0.0f).select(dh, 0.0f);
    }
  }
  return loss;
}

Status Mlp::Save(const std::string& path, const std::string& level, const std::string& team) const {
  const std::string part = path + ".part";
  {
    std::ofstream out(part);
    if (!out) {
      return Status::IoError(part + ": cannot create");
    }
    char buf[32];
    auto put = [&](float v) {
      std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(v));
      out << buf;
    };
    out << kMagic << " " << kFormatVersion << "\n";
    out << "team " << (team.empty() ? "-" : team) << "\nlevel " << (level.empty() ? "-" : level)
        << "\n";
    out << "sizes";
    for (int s : sizes_) {
      out << " " << s;
    }
    out << "\n";
    for (auto [name, v] : {std::pair{"mean", &mean_}, std::pair{"scale", &scale_}}) {
      out << name;
      for (Eigen::Index i = 0; i < v->size(); ++i) {
        out << " ";
        put((*v)(i));
      }
      out << "\n";
    }
    for (size_t l = 0; l < w_.size(); ++l) {
      out << "layer " << l << " " << w_[l].rows() << " " << w_[l].cols() << "\n";
      for (Eigen::Index r = 0; r < w_[l].rows(); ++r) {
        for (Eigen::Index c = 0; c < w_[l].cols(); ++c) {
          if (c > 0) {
            out << " ";
          }
          put(w_[l](r, c));
        }
        out << "\n";
      }
      out << "bias";
      for (Eigen::Index r = 0; r < b_[l].size(); ++r) {
        out << " ";
        put(b_[l](r));
      }
      out << "\n";
    }
    out << "end\n";
    out.flush();
    if (!out) {
      return Status::IoError(part + ": write failed");
    }
  }
  if (std::rename(part.c_str(), path.c_str()) != 0) {
    return Status::IoError(path + ": cannot rename " + part);
  }
  return Status::Ok();
}

Result<Mlp> Mlp::Load(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    return Status::NotFound(path + ": cannot open");
  }
  auto bad = [&](const std::string& what) { return Status::InvalidArgument(path + ": " + what); };
  std::string word;
  int version = 0;
  if (!(in >> word >> version) || word != kMagic) {
    return bad("not a kickoff receiver model");
  }
  if (version != kFormatVersion) {
    return bad("model format " + std::to_string(version) + " is not supported (this build reads " +
               std::to_string(kFormatVersion) + ")");
  }
  std::string team, level, line;
  if (!(in >> word >> team) || word != "team" || !(in >> word >> level) || word != "level" ||
      !(in >> word) || word != "sizes") {
    return bad("bad header");
  }
  std::getline(in, line);
  std::istringstream sizes_in(line);
  std::vector<int> sizes;
  for (int s; sizes_in >> s;) {
    if (s <= 0 || s > 100000) {
      return bad("bad layer size");
    }
    sizes.push_back(s);
  }
  if (sizes.size() < 2 || sizes.back() != kClasses) {
    return bad("sizes must end in 11 outputs");
  }
  Mlp m;
  m.sizes_ = sizes;
  m.mean_.resize(sizes[0]);
  m.scale_.resize(sizes[0]);
  for (auto [name, v] : {std::pair{"mean", &m.mean_}, std::pair{"scale", &m.scale_}}) {
    if (!(in >> word) || word != name) {
      return bad(std::string("expected ") + name);
    }
    for (Eigen::Index i = 0; i < v->size(); ++i) {
      if (!(in >> (*v)(i))) {
        return bad(std::string("short ") + name);
      }
    }
  }
  for (size_t l = 0; l + 1 < sizes.size(); ++l) {
    size_t index = 0;
    Eigen::Index rows = 0, cols = 0;
    if (!(in >> word >> index >> rows >> cols) || word != "layer" || index != l ||
        rows != sizes[l + 1] || cols != sizes[l]) {
      return bad("bad layer " + std::to_string(l) + " header");
    }
    Matrix w(rows, cols);
    for (Eigen::Index r = 0; r < rows; ++r) {
      for (Eigen::Index c = 0; c < cols; ++c) {
        if (!(in >> w(r, c))) {
          return bad("short layer " + std::to_string(l));
        }
      }
    }
    Vector b(rows);
    if (!(in >> word) || word != "bias") {
      return bad("expected bias of layer " + std::to_string(l));
    }
    for (Eigen::Index r = 0; r < rows; ++r) {
      if (!(in >> b(r))) {
        return bad("short bias of layer " + std::to_string(l));
      }
    }
    m.w_.push_back(std::move(w));
    m.b_.push_back(std::move(b));
  }
  if (!(in >> word) || word != "end") {
    return bad("missing end");
  }
  return m;
}

Accuracy Evaluate(const Mlp& model, const Dataset& d, const std::vector<int64_t>& rows) {
  Accuracy a;
  a.n = static_cast<int64_t>(rows.size());
  int64_t hit1 = 0, hit2 = 0;
  constexpr size_t kChunk = 2048;
  for (size_t begin = 0; begin < rows.size(); begin += kChunk) {
    const size_t end = std::min(rows.size(), begin + kChunk);
    Mlp::Matrix p = model.Logits(Gather(d, rows, begin, end));
    SoftmaxColumns(&p);
    for (Eigen::Index c = 0; c < p.cols(); ++c) {
      const int label = d.label[static_cast<size_t>(rows[begin + static_cast<size_t>(c)])];
      auto [first, second] = TopTwo(p.col(c));
      hit1 += first == label ? 1 : 0;
      hit2 += first == label || second == label ? 1 : 0;
      a.loss -= std::log(std::max(static_cast<double>(p(label, c)), 1e-30));
      ++a.confusion[static_cast<size_t>(label)][static_cast<size_t>(first)];
    }
  }
  if (a.n > 0) {
    a.top1 = static_cast<double>(hit1) / static_cast<double>(a.n);
    a.top2 = static_cast<double>(hit2) / static_cast<double>(a.n);
    a.loss /= static_cast<double>(a.n);
  }
  return a;
}

Result<TrainReport> Train(const Dataset& d, const Split& split, const TrainConfig& config,
                          Mlp* model, const std::function<void(const EpochStats&)>& progress) {
  if (split.train.empty()) {
    return Status::InvalidArgument("no training samples");
  }
  if (config.epochs <= 0 || config.batch_size <= 0 || config.learning_rate <= 0) {
    return Status::InvalidArgument("epochs, batch size and learning rate must be positive");
  }
  std::vector<int> sizes = {d.features};
  for (int h : config.hidden) {
    if (h <= 0) {
      return Status::InvalidArgument("hidden layer sizes must be positive");
    }
    sizes.push_back(h);
  }
  sizes.push_back(kClasses);
  Mlp m(sizes, config.seed);
  // Standardisation from the training rows (a constant column keeps scale 1).
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(d.features), sq = Eigen::VectorXd::Zero(d.features);
  for (int64_t r : split.train) {
    Eigen::VectorXd v = Eigen::Map<const Mlp::Vector>(d.row(r), d.features).cast<double>();
    sum += v;
    sq += v.cwiseProduct(v);
  }
  const double n = static_cast<double>(split.train.size());
  for (int f = 0; f < d.features; ++f) {
    const double mean = sum(f) / n;
    const double var = std::max(0.0, sq(f) / n - mean * mean);
    m.mean()(f) = static_cast<float>(mean);
    m.scale()(f) = var > 1e-12 ? static_cast<float>(1.0 / std::sqrt(var)) : 1.0f;
  }
  Adam adam;
  adam.Init(m.weights(), m.biases());
  std::mt19937_64 rng(config.seed ^ 0x9e3779b97f4a7c15ULL);
  std::vector<int64_t> order = split.train;
  TrainReport report;
  report.train_n = static_cast<int64_t>(split.train.size());
  Mlp best = m;
  double best_top1 = -1;
  int since_best = 0;
  std::vector<Mlp::Matrix> gw;
  std::vector<Mlp::Vector> gb;
  std::vector<int> labels;
  const std::vector<int64_t>& val = split.validation.empty() ? split.train : split.validation;
  for (int epoch = 1; epoch <= config.epochs; ++epoch) {
    std::shuffle(order.begin(), order.end(), rng);
    double loss_sum = 0;
    for (size_t begin = 0; begin < order.size(); begin += static_cast<size_t>(config.batch_size)) {
      const size_t end = std::min(order.size(), begin + static_cast<size_t>(config.batch_size));
      Mlp::Matrix xs = m.Standardise(Gather(d, order, begin, end));
      labels.clear();
      for (size_t i = begin; i < end; ++i) {
        labels.push_back(d.label[static_cast<size_t>(order[i])]);
      }
      loss_sum += m.Loss(xs, labels, &gw, &gb) * static_cast<double>(end - begin);
      adam.Step(config.learning_rate, m.weights(), m.biases(), gw, gb);
    }
    Accuracy v = Evaluate(m, d, val);
    EpochStats st{epoch, loss_sum / n, v.loss, v.top1, v.top2};
    report.curve.push_back(st);
    if (progress) {
      progress(st);
    }
    if (v.top1 > best_top1) {
      best_top1 = v.top1;
      best = m;
      report.best_epoch = epoch;
      since_best = 0;
    } else if (++since_best >= config.patience) {
      break;
    }
  }
  *model = std::move(best);
  report.validation = Evaluate(*model, d, val);
  report.test = Evaluate(*model, d, split.test);
  return report;
}

Baselines EvaluateBaselines(const Dataset& d, const std::vector<int64_t>& train_rows,
                            const std::vector<int64_t>& rows) {
  Baselines b;
  std::array<int64_t, kClasses> freq{};
  for (int64_t r : train_rows) {
    ++freq[static_cast<size_t>(d.label[static_cast<size_t>(r)])];
  }
  std::array<int, kClasses> by_freq;
  std::iota(by_freq.begin(), by_freq.end(), 0);
  std::stable_sort(by_freq.begin(), by_freq.end(), [&](int a, int c) {
    return freq[static_cast<size_t>(a)] > freq[static_cast<size_t>(c)];
  });
  int64_t mf1 = 0, mf2 = 0, nb1 = 0, nb2 = 0, h1 = 0, h2 = 0;
  for (int64_t r : rows) {
    const int label = d.label[static_cast<size_t>(r)];
    const bool self = label + 1 == d.passer[static_cast<size_t>(r)];
    mf1 += label == by_freq[0] ? 1 : 0;
    mf2 += label == by_freq[0] || label == by_freq[1] ? 1 : 0;
    // Nearest team-mates to the ball from the level-L positions, the passer excluded.
    const float* x = d.row(r);
    const double bx = x[0] * 105.0 - 52.5, by = x[1] * 68.0 - 34.0;
    std::vector<std::pair<double, int>> dist;
    for (int j = 0; j < kClasses; ++j) {
      const float px = x[4 + 2 * j], py = x[5 + 2 * j];
      if (px == -2.0f || j + 1 == d.passer[static_cast<size_t>(r)]) {
        continue;
      }
      dist.emplace_back(std::hypot(px * 105.0 - 52.5 - bx, py * 68.0 - 34.0 - by), j);
    }
    std::sort(dist.begin(), dist.end());
    nb1 += !dist.empty() && dist[0].second == label ? 1 : 0;
    nb2 +=
        (!dist.empty() && dist[0].second == label) || (dist.size() > 1 && dist[1].second == label)
            ? 1
            : 0;
    h1 += self ? 1 : 0;
    h2 += self || (!dist.empty() && dist[0].second == label) ? 1 : 0;
  }
  if (!rows.empty()) {
    const double n = static_cast<double>(rows.size());
    b.most_frequent_top1 = static_cast<double>(mf1) / n;
    b.most_frequent_top2 = static_cast<double>(mf2) / n;
    b.nearest_top1 = static_cast<double>(nb1) / n;
    b.nearest_top2 = static_cast<double>(nb2) / n;
    b.holder_top1 = static_cast<double>(h1) / n;
    b.holder_top2 = static_cast<double>(h2) / n;
  }
  return b;
}

}  // namespace kickoff::trainer
