#pragma once
// vsl::db::Transaction: RAII write transaction.

namespace vsl::db {

class Connection;

/// BEGIN IMMEDIATE on construction (takes the write lock up front, waiting up to the busy
/// timeout, so no deadlock or snapshot error can occur later); COMMIT on commit(); ROLLBACK in
/// the destructor unless commit() was called, so an exception leaves nothing written.
///
/// Nesting: inside an already open transaction it becomes a SAVEPOINT, so functions that use
/// their own Transaction compose into one outer transaction (all or nothing). Scopes must nest.
class Transaction {
  public:
    explicit Transaction(Connection& connection);
    ~Transaction();
    Transaction(Transaction&& other) noexcept;
    Transaction& operator=(Transaction&&) = delete;
    Transaction(const Transaction&) = delete;
    Transaction& operator=(const Transaction&) = delete;

    /// Makes the changes permanent (or, nested, part of the outer transaction). Throws Error.
    void commit();
    /// Undoes the changes now; the destructor does this when neither was called.
    void rollback();
    /// True until commit() or rollback().
    bool active() const noexcept { return connection_ != nullptr; }
    /// True when this is a SAVEPOINT inside an outer transaction.
    bool nested() const noexcept { return nested_; }

  private:
    Connection* connection_;
    bool nested_ = false;
};

/// A read snapshot: BEGIN (deferred) on construction, ended in the destructor, so that several
/// SELECTs see the same state of the database while writers go on (WAL). A no-op inside an
/// open transaction. Do not write through it.
class ReadTransaction {
  public:
    explicit ReadTransaction(Connection& connection);
    ~ReadTransaction();
    ReadTransaction(const ReadTransaction&) = delete;
    ReadTransaction& operator=(const ReadTransaction&) = delete;

  private:
    Connection* connection_ = nullptr;
};

} // namespace vsl::db
