// The window's side of assisted annotation (issue 12): the Assist dock, its keys, the
// proposal layer in the view. The work is AssistController's.

#include <QDockWidget>
#include <QMenuBar>
#include <QStatusBar>

#include "Scrollable.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/ui/AssistController.h"
#include "peduncle/ui/AssistPanel.h"
#include "peduncle/ui/CloudView.h"
#include "peduncle/ui/LabelDocument.h"
#include "peduncle/ui/LabelPanel.h"
#include "peduncle/ui/MainWindow.h"

namespace peduncle::ui {

namespace {

/// A proposal is shown in a lighter tint of its class's colour (half way to white).
core::Rgb proposalTint(const core::Rgb& c) {
  return {uint8_t((c[0] + 255) / 2), uint8_t((c[1] + 255) / 2), uint8_t((c[2] + 255) / 2)};
}

}  // namespace

void MainWindow::buildAssist() {
  m_assist = new AssistController(this);
  m_assistPanel = new AssistPanel;
  auto* dock = new QDockWidget("Assist", this);
  dock->setObjectName("assistDock");
  dock->setWidget(detail::scrollable(m_assistPanel));
  addDockWidget(Qt::RightDockWidgetArea, dock);

  connect(m_assistPanel, &AssistPanel::proposingChanged, m_assist, &AssistController::setEnabled);
  connect(m_assistPanel, &AssistPanel::acceptAllRequested, m_assist, &AssistController::acceptAll);
  connect(m_assistPanel, &AssistPanel::rejectRequested, m_assist, &AssistController::reject);
  connect(m_assistPanel, &AssistPanel::cancelRequested, m_assist, &AssistController::cancel);
  connect(m_assist, &AssistController::busyChanged, m_assistPanel, &AssistPanel::setBusy);
  connect(m_assist, &AssistController::progress, m_assistPanel, &AssistPanel::setProgress);
  connect(m_assist, &AssistController::failed, this,
          [this](const QString& message) { statusBar()->showMessage(message, 8000); });
  connect(m_assist, &AssistController::picked, this, [this](int n) {
    statusBar()->showMessage(
        n ? QString("Labelled %1 points").arg(n) : QString("Nothing to pick under the pointer"),
        4000);
  });
  connect(m_assist, &AssistController::proposalChanged, this,
          [this](const std::vector<uint32_t>& previous) {
            m_assistPanel->setSummary(m_assist->summary());
            if (!m_doc)
              return;
            m_view->refreshColours(previous);
            std::map<uint32_t, std::vector<uint32_t>> byClass;
            const auto& proposal = m_assist->proposal();
            for (std::size_t i = 0; i < proposal.size(); ++i)
              if (proposal[i])
                byClass[proposal[i]].push_back(uint32_t(i));
            for (const auto& [id, points] : byClass)
              if (const auto* c = m_schema->find(id))
                m_view->showPreview(points, proposalTint(c->colour));
          });

  QMenu* menu = menuBar()->addMenu("&Assist");
  QAction* propose = menu->addAction("&Propose labels");
  propose->setCheckable(true);
  propose->setShortcut(QKeySequence("P"));
  propose->setObjectName("actionAssistPropose");
  connect(propose, &QAction::toggled, m_assistPanel, &AssistPanel::setProposing);
  connect(m_assistPanel, &AssistPanel::proposingChanged, propose, &QAction::setChecked);
  QAction* accept =
      menu->addAction("&Accept all proposals", m_assist, &AssistController::acceptAll);
  accept->setShortcut(QKeySequence("A"));
  QAction* acceptOne = menu->addAction("Accept the &cluster under the pointer", this, [this] {
    if (m_doc && m_hovered >= 0 && m_assist->acceptCluster(uint32_t(m_hovered)) == 0)
      statusBar()->showMessage("No proposal under the pointer to accept", 4000);
  });
  acceptOne->setShortcut(QKeySequence("Shift+A"));
  acceptOne->setObjectName("actionAssistAcceptCluster");
  QAction* reject = menu->addAction("&Reject proposals", m_assist, &AssistController::reject);
  reject->setShortcut(QKeySequence("N"));
  menu->addSeparator();
  // One click: the point under the pointer.
  QAction* fruit = menu->addAction("One-click &fruit under the pointer", this, [this] {
    if (m_doc && m_hovered >= 0)
      m_assist->pickFruit(uint32_t(m_hovered), m_labelPanel->lockedClasses());
  });
  fruit->setShortcut(QKeySequence("U"));
  fruit->setObjectName("actionAssistFruit");
  QAction* stalk = menu->addAction("One-click &peduncle under the pointer", this, [this] {
    if (m_doc && m_hovered >= 0)
      m_assist->pickStalk(uint32_t(m_hovered), m_labelPanel->lockedClasses());
  });
  stalk->setShortcut(QKeySequence("J"));
  stalk->setObjectName("actionAssistStalk");
}

}  // namespace peduncle::ui
