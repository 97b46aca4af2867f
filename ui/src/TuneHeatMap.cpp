#include "peduncle/ui/TuneHeatMap.h"

#include <QEvent>
#include <QHelpEvent>
#include <QMouseEvent>
#include <QPainter>
#include <QToolTip>

#include <algorithm>
#include <cmath>

namespace peduncle::ui {

namespace {

constexpr int kMaxCellWidth = 110, kMaxCellHeight = 60;
constexpr int kHintCellWidth = 64, kHintCellHeight = 40;
constexpr int kMinCellWidth = 22, kMinCellHeight = 18;

QString number(double v) {
  return QString::number(v, 'g', 6);
}

QString log2Of(double v) {
  return QString::number(std::log2(v), 'f', 2);
}

}  // namespace

TuneHeatMap::TuneHeatMap(const core::TuneHeatmapLayout& layout, QWidget* parent)
    : QWidget(parent), m_layout(layout) {
  qRegisterMetaType<peduncle::core::Kernel>();
  setMouseTracking(true);
  setObjectName(QString("tuneHeatMap_") + core::kernelName(layout.kernel));
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Preferred);
  m_folds.assign(m_layout.gammas.size(), std::vector<std::vector<double>>(m_layout.Cs.size()));
  setResults({}, {}, 0, 1);
}

double TuneHeatMap::gamma(int gammaIndex) const {
  return gammaIndex >= 0 && gammaIndex < gammaCount()
             ? m_layout.gammas[static_cast<std::size_t>(gammaIndex)]
             : std::nan("");
}

double TuneHeatMap::C(int cIndex) const {
  return cIndex >= 0 && cIndex < cCount() ? m_layout.Cs[static_cast<std::size_t>(cIndex)]
                                          : std::nan("");
}

bool TuneHeatMap::validCell(int gammaIndex, int cIndex) const {
  return gammaIndex >= 0 && gammaIndex < gammaCount() && cIndex >= 0 && cIndex < cCount();
}

void TuneHeatMap::setResults(const std::vector<double>& means,
                             const std::vector<std::vector<double>>& foldAucs, double lo, double hi,
                             const std::vector<double>& bestOf) {
  // This map's best: the grid's best rule (first of the highest) over its own cells only.
  const std::vector<double>& candidates = bestOf.size() == means.size() ? bestOf : means;
  std::vector<double> mine(means.size(), std::nan("")), mineBest(means.size(), std::nan(""));
  for (std::size_t r = 0; r < m_layout.cell.size(); ++r)
    for (std::size_t c = 0; c < m_layout.cell[r].size(); ++c) {
      const std::ptrdiff_t index = m_layout.cell[r][c];
      const bool known = index >= 0 && static_cast<std::size_t>(index) < means.size();
      if (known) {
        mine[static_cast<std::size_t>(index)] = means[static_cast<std::size_t>(index)];
        mineBest[static_cast<std::size_t>(index)] = candidates[static_cast<std::size_t>(index)];
      }
      const bool hasFolds = index >= 0 && static_cast<std::size_t>(index) < foldAucs.size();
      m_folds[r][c] = hasFolds ? foldAucs[static_cast<std::size_t>(index)] : std::vector<double>{};
    }
  m_spec = plot::tuneHeatmapSpec(m_layout, mine, lo, hi, core::bestMeanIndex(mineBest));
  m_spec.hatchMissing = true;
  update();
  if (m_hover.x() >= 0 && QToolTip::isVisible() && underMouse())
    QToolTip::showText(QCursor::pos(), cellToolTip(m_hover.y(), m_hover.x()), this);
}

double TuneHeatMap::value(int gammaIndex, int cIndex) const {
  if (!validCell(gammaIndex, cIndex) ||
      static_cast<std::size_t>(gammaIndex) >= m_spec.values.size())
    return std::nan("");
  return m_spec.values[static_cast<std::size_t>(gammaIndex)][static_cast<std::size_t>(cIndex)];
}

bool TuneHeatMap::isFinished(int gammaIndex, int cIndex) const {
  return !std::isnan(value(gammaIndex, cIndex));
}

std::vector<double> TuneHeatMap::foldAucs(int gammaIndex, int cIndex) const {
  if (!validCell(gammaIndex, cIndex))
    return {};
  return m_folds[static_cast<std::size_t>(gammaIndex)][static_cast<std::size_t>(cIndex)];
}

int TuneHeatMap::finishedCount() const {
  int n = 0;
  for (int r = 0; r < gammaCount(); ++r)
    for (int c = 0; c < cCount(); ++c)
      n += isFinished(r, c);
  return n;
}

bool TuneHeatMap::bestCell(int* gammaIndex, int* cIndex) const {
  if (m_spec.bestRow < 0 || m_spec.bestCol < 0)
    return false;
  *gammaIndex = m_spec.bestRow;
  *cIndex = m_spec.bestCol;
  return true;
}

plot::HeatmapGeometry TuneHeatMap::geometryFor(const QRect& area) const {
  plot::HeatmapGeometry g;
  g.rows = gammaCount();
  g.cols = cCount();
  const QRect room = area.marginsRemoved(plot::heatmapMargins());
  const int cellWidth =
      std::clamp(g.cols > 0 ? room.width() / g.cols : 0, kMinCellWidth, kMaxCellWidth);
  const int cellHeight =
      std::clamp(g.rows > 0 ? room.height() / g.rows : 0, kMinCellHeight, kMaxCellHeight);
  const int width = cellWidth * g.cols, height = cellHeight * g.rows;
  // Centred across, at the top: a one-row map does not stretch to the widget's height.
  g.grid = QRect(room.left() + std::max(0, (room.width() - width) / 2), room.top(), width, height);
  return g;
}

QRect TuneHeatMap::cellRect(int gammaIndex, int cIndex) const {
  if (!validCell(gammaIndex, cIndex))
    return {};
  return geometryFor(rect()).cellRect(gammaIndex, cIndex);
}

bool TuneHeatMap::cellAt(const QPoint& position, int* gammaIndex, int* cIndex) const {
  return geometryFor(rect()).cellAt(position, gammaIndex, cIndex);
}

QString TuneHeatMap::cellToolTip(int gammaIndex, int cIndex) const {
  if (!validCell(gammaIndex, cIndex))
    return {};
  const bool linear = kernel() == core::Kernel::Linear;
  QString text = QString::fromUtf8(core::kernelName(kernel()));
  if (kernel() == core::Kernel::Poly)
    text += QString(" (degree %1)").arg(m_layout.degree);
  if (!linear)
    text +=
        QString(", gamma %1 (log2 %2)").arg(number(gamma(gammaIndex)), log2Of(gamma(gammaIndex)));
  text += QString(", C %1 (log2 %2)").arg(number(C(cIndex)), log2Of(C(cIndex)));
  if (m_layout.cell[static_cast<std::size_t>(gammaIndex)][static_cast<std::size_t>(cIndex)] < 0)
    return text + "\nnot in the grid";
  const auto folds = foldAucs(gammaIndex, cIndex);
  int done = 0;
  QStringList perFold;
  for (std::size_t f = 0; f < folds.size(); ++f) {
    const bool have = !std::isnan(folds[f]);
    done += have;
    perFold << QString("fold %1: %2")
                   .arg(f + 1)
                   .arg(have ? QString::number(folds[f], 'f', 4) : QString("..."));
  }
  if (isFinished(gammaIndex, cIndex))
    text += QString("\nmean validation AUC %1 over %2 fold%3")
                .arg(value(gammaIndex, cIndex), 0, 'f', 4)
                .arg(folds.size())
                .arg(folds.size() == 1 ? "" : "s");
  else
    text += QString("\nnot finished (%1 of %2 folds)").arg(done).arg(folds.size());
  if (!perFold.isEmpty())
    text += "\n" + perFold.join(", ");
  if (isFinished(gammaIndex, cIndex))
    text += "\nclick to train this setting and apply it";
  return text;
}

void TuneHeatMap::paintInto(QPainter& painter, const QRect& area) const {
  plot::paintHeatmap(painter, m_spec, geometryFor(area));
}

QImage TuneHeatMap::toImage(const QSize& size) const {
  QImage image(size, QImage::Format_RGB32);
  image.fill(Qt::white);
  QPainter p(&image);
  p.setRenderHint(QPainter::Antialiasing);
  paintInto(p, QRect(QPoint(0, 0), size));
  return image;
}

QSize TuneHeatMap::sizeHint() const {
  const QMargins m = plot::heatmapMargins();
  return QSize(m.left() + m.right() + kHintCellWidth * std::max(1, cCount()),
               m.top() + m.bottom() + kHintCellHeight * std::max(1, gammaCount()));
}

QSize TuneHeatMap::minimumSizeHint() const {
  const QMargins m = plot::heatmapMargins();
  return QSize(m.left() + m.right() + kMinCellWidth * std::max(1, cCount()),
               m.top() + m.bottom() + kMinCellHeight * std::max(1, gammaCount()));
}

void TuneHeatMap::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), Qt::white);
  p.setRenderHint(QPainter::Antialiasing);
  const plot::HeatmapGeometry g = geometryFor(rect());
  plot::paintHeatmap(p, m_spec, g);
  if (m_hover.x() >= 0 && isFinished(m_hover.y(), m_hover.x())) {
    p.setPen(QPen(Qt::black, 1, Qt::DashLine));
    p.setBrush(Qt::NoBrush);
    p.drawRect(g.cellRect(m_hover.y(), m_hover.x()).adjusted(3, 3, -3, -3));
  }
}

bool TuneHeatMap::event(QEvent* e) {
  if (e->type() == QEvent::ToolTip) {
    auto* help = static_cast<QHelpEvent*>(e);
    int r = -1, c = -1;
    if (cellAt(help->pos(), &r, &c))
      QToolTip::showText(help->globalPos(), cellToolTip(r, c), this, cellRect(r, c));
    else
      QToolTip::hideText();
    return true;
  }
  return QWidget::event(e);
}

void TuneHeatMap::mousePressEvent(QMouseEvent* e) {
  int r = -1, c = -1;
  m_pressed = QPoint(-1, -1);
  if (e->button() == Qt::LeftButton && cellAt(e->pos(), &r, &c) && isFinished(r, c))
    m_pressed = QPoint(c, r);
  e->accept();
}

void TuneHeatMap::mouseReleaseEvent(QMouseEvent* e) {
  int r = -1, c = -1;
  const QPoint pressed = m_pressed;
  m_pressed = QPoint(-1, -1);
  if (e->button() != Qt::LeftButton || pressed.x() < 0 || !cellAt(e->pos(), &r, &c) ||
      QPoint(c, r) != pressed || !isFinished(r, c))
    return;
  emit cellClicked(kernel(), gamma(r), C(c));
}

void TuneHeatMap::mouseMoveEvent(QMouseEvent* e) {
  int r = -1, c = -1;
  const QPoint hover = cellAt(e->pos(), &r, &c) ? QPoint(c, r) : QPoint(-1, -1);
  if (hover != m_hover) {
    m_hover = hover;
    setCursor(hover.x() >= 0 && isFinished(r, c) ? Qt::PointingHandCursor : Qt::ArrowCursor);
    update();
  }
}

void TuneHeatMap::leaveEvent(QEvent*) {
  m_hover = QPoint(-1, -1);
  unsetCursor();
  update();
}

}  // namespace peduncle::ui
