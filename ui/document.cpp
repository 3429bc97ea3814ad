#include "ui/document.h"

#include "util/error.h"

namespace plume::ui {

// ---- UndoStack -----------------------------------------------------------------------------

void UndoStack::push(std::unique_ptr<Command> command) {
  for (const auto& c : redo_) bytes_ -= c->bytes();
  redo_.clear();
  redoIds_.clear();
  bytes_ += command->bytes();
  undo_.push_back(std::move(command));
  undoIds_.push_back(nextId_++);
  trim();
}

void UndoStack::moveToRedo() {
  if (undo_.empty()) return;
  redo_.push_back(std::move(undo_.back()));
  redoIds_.push_back(undoIds_.back());
  undo_.pop_back();
  undoIds_.pop_back();
}

void UndoStack::moveToUndo() {
  if (redo_.empty()) return;
  undo_.push_back(std::move(redo_.back()));
  undoIds_.push_back(redoIds_.back());
  redo_.pop_back();
  redoIds_.pop_back();
}

void UndoStack::setBudget(std::size_t bytes) {
  budget_ = bytes;
  trim();
}

void UndoStack::trim() {
  // The redo side goes first (it is the furthest from the present), then the oldest undo steps;
  // the newest undo step always stays.
  while (bytes_ > budget_ && !redo_.empty()) {
    bytes_ -= redo_.front()->bytes();
    redo_.erase(redo_.begin());
    redoIds_.erase(redoIds_.begin());
    ++dropped_;
  }
  while (bytes_ > budget_ && undo_.size() > 1) {
    bytes_ -= undo_.front()->bytes();
    undo_.pop_front();
    undoIds_.pop_front();
    ++dropped_;
  }
  account_.set(bytes_);
}

// ---- Document ------------------------------------------------------------------------------

Document::Document(std::filesystem::path dir, project::Project project, std::size_t undoBudgetBytes)
    : dir_(std::move(dir)), project_(std::move(project)), history_(undoBudgetBytes) {}

void Document::changed(const Command& command) {
  ++revision_;
  bool annotation = false;
  for (const Change& c : command.changes()) {
    annotation |= c.annotation();
    changes_.push_back(c);
  }
  if (annotation) ++annotationRevision_;
}

void Document::execute(std::unique_ptr<Command> command) {
  command->apply(project_);
  changed(*command);
  history_.push(std::move(command));
}

void Document::pushApplied(std::unique_ptr<Command> command) {
  liveDirty_ = false;
  changed(*command);
  history_.push(std::move(command));
}

bool Document::undo() {
  Command* c = history_.undoTop();
  if (!c) return false;
  c->revert(project_);
  changed(*c);
  history_.moveToRedo();
  return true;
}

bool Document::redo() {
  Command* c = history_.redoTop();
  if (!c) return false;
  c->apply(project_);
  changed(*c);
  history_.moveToUndo();
  return true;
}

std::vector<Change> Document::takeChanges() {
  std::vector<Change> out;
  out.swap(changes_);
  return out;
}

std::shared_ptr<const project::Project> Document::snapshot() {
  if (!snapshot_ || snapshotRevision_ != revision_) {
    snapshot_ = std::make_shared<const project::Project>(project_);
    snapshotRevision_ = revision_;
  }
  return snapshot_;
}

}  // namespace plume::ui
