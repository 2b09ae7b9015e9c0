//! Saved designs in SQLite (bundled): one row per design, the document as JSON, its key figures beside it.
//! WAL journal with `synchronous = FULL`: every save is one transaction, so a design is never half-written,
//! even if the process is killed in the middle of a save. Each row has a version; an update names the
//! version it replaces, so two tabs cannot silently overwrite each other.

use std::path::Path;
use std::sync::Mutex;

use rusqlite::{Connection, OptionalExtension, params};
use serde::Serialize;
use serde_json::Value;

use crate::model::Doc;

/// What can go wrong with the store.
#[derive(Debug)]
pub enum DbError {
    /// No design with this id.
    NotFound(i64),
    /// The design changed since it was read (another tab saved it): the version it has now.
    Conflict(i64),
    /// SQLite failed (disk full, a corrupt file, ...).
    Sqlite(String),
}

impl From<rusqlite::Error> for DbError {
    fn from(e: rusqlite::Error) -> Self {
        DbError::Sqlite(e.to_string())
    }
}

impl std::fmt::Display for DbError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DbError::NotFound(id) => write!(f, "no design with id {id}"),
            DbError::Conflict(v) => write!(
                f,
                "the design was changed elsewhere (now at version {v}): reload it or save as new"
            ),
            DbError::Sqlite(m) => write!(f, "database: {m}"),
        }
    }
}

/// A row of the results list.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    /// Id.
    pub id: i64,
    /// Name.
    pub name: String,
    /// Version (1 on creation, +1 per save).
    pub version: i64,
    /// Key figures (JSON).
    pub summary: Value,
    /// Last saved (UTC, ISO 8601).
    pub updated: String,
}

/// A saved design.
#[derive(Clone, Debug, Serialize)]
pub struct Saved {
    /// Its row.
    #[serde(flatten)]
    pub row: Row,
    /// The document.
    pub doc: Doc,
}

/// The store.
pub struct Store {
    conn: Mutex<Connection>,
}

const SCHEMA: &str = "
CREATE TABLE IF NOT EXISTS designs (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    name TEXT NOT NULL,
    doc TEXT NOT NULL,
    summary TEXT NOT NULL,
    version INTEGER NOT NULL DEFAULT 1,
    created TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
    updated TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);
";

impl Store {
    /// Opens (or creates) the database at `path`. The designs are the user's alone: a new file (and a new
    /// directory for it) is created readable and writable by its owner only (`0600`, `0700`), an existing
    /// one readable by others is made so; SQLite gives its journal files the database file's mode.
    pub fn open(path: &Path) -> Result<Store, DbError> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            private_dir(dir)
                .map_err(|e| DbError::Sqlite(format!("cannot create {}: {e}", dir.display())))?;
        }
        private_file(path)
            .map_err(|e| DbError::Sqlite(format!("cannot create {}: {e}", path.display())))?;
        let conn = Connection::open(path)?;
        conn.busy_timeout(std::time::Duration::from_secs(5))?;
        let mode: String = conn.query_row("PRAGMA journal_mode = WAL", [], |r| r.get(0))?;
        if !mode.eq_ignore_ascii_case("wal") {
            return Err(DbError::Sqlite(format!(
                "the database refused WAL mode (journal_mode = {mode})"
            )));
        }
        conn.execute_batch("PRAGMA synchronous = FULL; PRAGMA foreign_keys = ON;")?;
        conn.execute_batch(SCHEMA)?;
        Ok(Store {
            conn: Mutex::new(conn),
        })
    }

    fn conn(&self) -> std::sync::MutexGuard<'_, Connection> {
        // a panic while holding the lock cannot leave a half-done transaction (SQLite rolls it back)
        self.conn.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Every design, newest first.
    pub fn list(&self) -> Result<Vec<Row>, DbError> {
        let c = self.conn();
        let mut st = c.prepare(
            "SELECT id, name, version, summary, updated FROM designs ORDER BY updated DESC, id DESC",
        )?;
        let rows = st
            .query_map([], |r| {
                Ok(Row {
                    id: r.get(0)?,
                    name: r.get(1)?,
                    version: r.get(2)?,
                    summary: serde_json::from_str(&r.get::<_, String>(3)?).unwrap_or(Value::Null),
                    updated: r.get(4)?,
                })
            })?
            .collect::<Result<Vec<_>, _>>()?;
        Ok(rows)
    }

    /// One design.
    pub fn get(&self, id: i64) -> Result<Saved, DbError> {
        let c = self.conn();
        let row = c
            .query_row(
                "SELECT id, name, version, summary, updated, doc FROM designs WHERE id = ?1",
                [id],
                |r| {
                    Ok((
                        Row {
                            id: r.get(0)?,
                            name: r.get(1)?,
                            version: r.get(2)?,
                            summary: serde_json::from_str(&r.get::<_, String>(3)?)
                                .unwrap_or(Value::Null),
                            updated: r.get(4)?,
                        },
                        r.get::<_, String>(5)?,
                    ))
                },
            )
            .optional()?
            .ok_or(DbError::NotFound(id))?;
        let doc: Doc = serde_json::from_str(&row.1)
            .map_err(|e| DbError::Sqlite(format!("design {id} is unreadable: {e}")))?;
        Ok(Saved { row: row.0, doc })
    }

    /// Saves a new design; returns its id.
    pub fn create(&self, doc: &Doc, summary: &Value) -> Result<Row, DbError> {
        let mut c = self.conn();
        let tx = c.transaction()?;
        tx.execute(
            "INSERT INTO designs (name, doc, summary) VALUES (?1, ?2, ?3)",
            params![doc.name, json(doc)?, summary.to_string()],
        )?;
        let id = tx.last_insert_rowid();
        tx.commit()?;
        drop(c);
        Ok(self.get(id)?.row)
    }

    /// Replaces design `id` at version `version` (else [`DbError::Conflict`]).
    pub fn update(
        &self,
        id: i64,
        version: i64,
        doc: &Doc,
        summary: &Value,
    ) -> Result<Row, DbError> {
        let mut c = self.conn();
        let tx = c.transaction()?;
        let n = tx.execute(
            "UPDATE designs SET name = ?1, doc = ?2, summary = ?3, version = version + 1,
             updated = strftime('%Y-%m-%dT%H:%M:%fZ', 'now') WHERE id = ?4 AND version = ?5",
            params![doc.name, json(doc)?, summary.to_string(), id, version],
        )?;
        if n == 0 {
            let now: Option<i64> = tx
                .query_row("SELECT version FROM designs WHERE id = ?1", [id], |r| {
                    r.get(0)
                })
                .optional()?;
            return Err(match now {
                None => DbError::NotFound(id),
                Some(v) => DbError::Conflict(v),
            });
        }
        tx.commit()?;
        drop(c);
        Ok(self.get(id)?.row)
    }

    /// Renames design `id` (its document's name too), read and written in one transaction so that a save
    /// from another tab in between is not lost.
    pub fn rename(&self, id: i64, name: &str) -> Result<Row, DbError> {
        let mut c = self.conn();
        let tx = c.transaction()?;
        let text: String = tx
            .query_row("SELECT doc FROM designs WHERE id = ?1", [id], |r| r.get(0))
            .optional()?
            .ok_or(DbError::NotFound(id))?;
        let mut doc: Doc = serde_json::from_str(&text)
            .map_err(|e| DbError::Sqlite(format!("design {id} is unreadable: {e}")))?;
        doc.name = name.to_string();
        tx.execute(
            "UPDATE designs SET name = ?1, doc = ?2, version = version + 1,
             updated = strftime('%Y-%m-%dT%H:%M:%fZ', 'now') WHERE id = ?3",
            params![name, json(&doc)?, id],
        )?;
        tx.commit()?;
        drop(c);
        Ok(self.get(id)?.row)
    }

    /// Copies design `id` under "NAME (copy)".
    pub fn duplicate(&self, id: i64) -> Result<Row, DbError> {
        let s = self.get(id)?;
        let mut doc = s.doc;
        doc.name = format!("{} (copy)", doc.name);
        self.create(&doc, &s.row.summary)
    }

    /// Deletes design `id`.
    pub fn delete(&self, id: i64) -> Result<(), DbError> {
        let mut c = self.conn();
        let tx = c.transaction()?;
        let n = tx.execute("DELETE FROM designs WHERE id = ?1", [id])?;
        tx.commit()?;
        if n == 0 {
            return Err(DbError::NotFound(id));
        }
        Ok(())
    }

    /// `PRAGMA integrity_check` (for tests and the health endpoint).
    pub fn integrity(&self) -> Result<String, DbError> {
        Ok(self
            .conn()
            .query_row("PRAGMA integrity_check", [], |r| r.get(0))?)
    }
}

#[cfg(unix)]
fn private_dir(dir: &Path) -> std::io::Result<()> {
    use std::os::unix::fs::DirBuilderExt;
    if dir.is_dir() {
        return Ok(());
    }
    std::fs::DirBuilder::new()
        .recursive(true)
        .mode(0o700)
        .create(dir)
}

#[cfg(not(unix))]
fn private_dir(dir: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)
}

/// The database file, created `0600` before SQLite opens it (SQLite would create it `0644`); an existing
/// file (and its journal files) readable by the group or others is restricted to its owner.
#[cfg(unix)]
fn private_file(path: &Path) -> std::io::Result<()> {
    use std::os::unix::fs::{OpenOptionsExt, PermissionsExt};
    match std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .mode(0o600)
        .open(path)
    {
        Ok(_) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
            let mut files = vec![path.to_path_buf()];
            for ext in ["-wal", "-shm", "-journal"] {
                let mut p = path.as_os_str().to_owned();
                p.push(ext);
                files.push(p.into());
            }
            for f in files.iter().filter(|f| f.exists()) {
                let mode = std::fs::metadata(f)?.permissions().mode();
                if mode & 0o077 != 0 {
                    std::fs::set_permissions(f, std::fs::Permissions::from_mode(mode & 0o700))?;
                }
            }
            Ok(())
        }
        Err(e) => Err(e),
    }
}

#[cfg(not(unix))]
fn private_file(_: &Path) -> std::io::Result<()> {
    Ok(())
}

fn json(doc: &Doc) -> Result<String, DbError> {
    serde_json::to_string(doc).map_err(|e| DbError::Sqlite(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn create_update_conflict_rename_duplicate_delete() {
        let dir = std::env::temp_dir().join(format!("seigyo-db-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let s = Store::open(&dir.join("a.sqlite3")).unwrap();
        let doc = Doc::default();
        let r = s.create(&doc, &serde_json::json!({"x": 1})).unwrap();
        assert_eq!(r.version, 1);
        let r2 = s
            .update(r.id, 1, &doc, &serde_json::json!({"x": 2}))
            .unwrap();
        assert_eq!(r2.version, 2);
        // a second tab still at version 1
        assert!(matches!(
            s.update(r.id, 1, &doc, &Value::Null),
            Err(DbError::Conflict(2))
        ));
        let r3 = s.rename(r.id, "renamed").unwrap();
        assert_eq!((r3.name.as_str(), r3.version), ("renamed", 3));
        assert_eq!(s.get(r.id).unwrap().doc.name, "renamed");
        let c = s.duplicate(r.id).unwrap();
        assert_eq!(c.name, "renamed (copy)");
        assert_eq!(s.list().unwrap().len(), 2);
        s.delete(r.id).unwrap();
        assert!(matches!(s.get(r.id), Err(DbError::NotFound(_))));
        assert!(matches!(s.delete(r.id), Err(DbError::NotFound(_))));
        assert_eq!(s.integrity().unwrap(), "ok");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
