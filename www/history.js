// Undo/redo over immutable snapshots of the user's edits (via-points and their selection).
// A snapshot is any plain value; the caller never mutates one after pushing it.

export class History {
  constructor(limit = 200) {
    this.limit = limit;
    this.past = [];
    this.future = [];
    this.present = null;
  }

  /** Starts over from `snapshot` (a new letter, a new fit): nothing to undo. */
  reset(snapshot) {
    this.past = [];
    this.future = [];
    this.present = snapshot;
  }

  /** Records `snapshot` as the new present; the old one becomes undoable. */
  push(snapshot) {
    if (this.present !== null) this.past.push(this.present);
    if (this.past.length > this.limit) this.past.shift();
    this.present = snapshot;
    this.future = [];
  }

  get canUndo() {
    return this.past.length > 0;
  }

  get canRedo() {
    return this.future.length > 0;
  }

  /** Steps back; returns the snapshot to restore, or null if there is none. */
  undo() {
    if (!this.canUndo) return null;
    this.future.push(this.present);
    this.present = this.past.pop();
    return this.present;
  }

  /** Steps forward again; returns the snapshot to restore, or null. */
  redo() {
    if (!this.canRedo) return null;
    this.past.push(this.present);
    this.present = this.future.pop();
    return this.present;
  }
}
