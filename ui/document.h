#pragma once
/// The open project as an editing model: the working project::Project, one undo stack of
/// commands (ui/commands.h) under a memory budget, the saved/modified state, and immutable
/// snapshots that saves and background jobs read while the artist goes on painting.
///
/// Threading: a Document belongs to the UI thread. snapshot() hands out a
/// shared_ptr<const Project> copy made at most once per revision; jobs keep it as long as they
/// like, and later edits never touch it.
#include <cstdint>
#include <deque>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "project/project.h"
#include "ui/commands.h"
#include "util/memory_budget.h"

namespace plume::ui {

/// The undo history: commands already applied (undo side) and undone ones (redo side). Its
/// size is the sum of Command::bytes(); beyond the budget the oldest steps are dropped (never
/// the newest one), and droppedSteps() counts them so the app can say so.
class UndoStack {
 public:
  explicit UndoStack(std::size_t budgetBytes = defaultBudget()) : budget_(budgetBytes) {}
  /// A share of the process's memory budget (util/memory_budget.h), at most 512 MiB; what the
  /// history holds is counted against the budget.
  static std::size_t defaultBudget() { return memory::share(0.1, std::uint64_t(512) << 20); }

  /// Records an applied command: clears the redo side, then trims to the budget.
  void push(std::unique_ptr<Command> command);
  /// The command to undo / redo next, moved between the sides; null when there is none.
  Command* undoTop() const { return undo_.empty() ? nullptr : undo_.back().get(); }
  Command* redoTop() const { return redo_.empty() ? nullptr : redo_.back().get(); }
  void moveToRedo();
  void moveToUndo();

  std::size_t bytes() const { return bytes_; }
  std::size_t budget() const { return budget_; }
  void setBudget(std::size_t bytes);
  std::size_t undoSteps() const { return undo_.size(); }
  std::size_t redoSteps() const { return redo_.size(); }
  std::size_t droppedSteps() const { return dropped_; }
  /// Identity of the state the undo side leads to: the id of its top command (0: the state
  /// the history started from). Ids grow with every push and are never reused.
  std::uint64_t stateId() const { return undoIds_.empty() ? 0 : undoIds_.back(); }

 private:
  void trim();
  std::deque<std::unique_ptr<Command>> undo_;
  std::deque<std::uint64_t> undoIds_;
  std::vector<std::unique_ptr<Command>> redo_;
  std::vector<std::uint64_t> redoIds_;
  std::size_t bytes_ = 0;
  std::size_t budget_;
  std::size_t dropped_ = 0;
  std::uint64_t nextId_ = 1;
  memory::Account account_;
};

class Document {
 public:
  Document(std::filesystem::path dir, project::Project project, std::size_t undoBudgetBytes = UndoStack::defaultBudget());

  const std::filesystem::path& dir() const { return dir_; }
  const project::Project& project() const { return project_; }

  /// Applies `command` and records it.
  void execute(std::unique_ptr<Command> command);
  /// Records a command whose effect is already in the project (a brush drag paints live and
  /// hands over its patch on release).
  void pushApplied(std::unique_ptr<Command> command);
  /// Undo / redo one step; false when there is none.
  bool undo();
  bool redo();
  const UndoStack& history() const { return history_; }
  void setUndoBudget(std::size_t bytes) { history_.setBudget(bytes); }

  /// Direct access for a tool's live edit (a drag in progress). The caller reports what it
  /// changed with touch() and finishes with pushApplied().
  project::Project& editLive() {
    ++revision_;
    ++annotationRevision_;
    return project_;
  }
  void touch(const Change& change) { changes_.push_back(change); }

  /// Changes since the last call (for textures and overlays that mirror the project).
  std::vector<Change> takeChanges();

  /// A copy of the project as it is now, shared until the next edit.
  std::shared_ptr<const project::Project> snapshot();
  /// Increases with every edit, undo and redo.
  std::uint64_t revision() const { return revision_; }
  /// Increases with the edits of what training reads (exemplars, layers, strokes), not with
  /// edits of the render settings alone.
  std::uint64_t annotationRevision() const { return annotationRevision_; }

  /// Modified since the last save (or since opening).
  bool modified() const { return history_.stateId() != savedState_ || liveDirty_; }
  /// Call when a save of the snapshot taken at `stateId` (history().stateId() then) succeeded.
  void markSaved(std::uint64_t stateId) { savedState_ = stateId; }
  /// Modified whatever the history says (a project restored from its recovery copy).
  void markModified() { savedState_ = ~std::uint64_t(0); }
  /// After Save As: the project lives in `dir` now.
  void moveTo(std::filesystem::path dir) { dir_ = std::move(dir); }
  /// A live edit is under way (set by tools between press and release).
  void setLiveEdit(bool on) { liveDirty_ = on; }
  bool liveEdit() const { return liveDirty_; }

 private:
  void changed(const Command& command);

  std::filesystem::path dir_;
  project::Project project_;
  UndoStack history_;
  std::vector<Change> changes_;
  std::uint64_t revision_ = 0;
  std::uint64_t annotationRevision_ = 0;
  std::uint64_t savedState_ = 0;
  bool liveDirty_ = false;
  std::shared_ptr<const project::Project> snapshot_;
  std::uint64_t snapshotRevision_ = ~std::uint64_t(0);
};

}  // namespace plume::ui
