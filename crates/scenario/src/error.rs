//! Errors of scenario loading and closed-loop runs. Scenario errors name the file and line.
use std::path::PathBuf;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum ScenarioError {
    #[error("{}:{line}:{col}: {message}", file.display())]
    Parse { file: PathBuf, line: usize, col: usize, message: String },
    #[error("{}:{line}: {message}", file.display())]
    Invalid { file: PathBuf, line: usize, message: String },
    #[error("{}: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
    #[error("robot model: {0}")]
    Model(#[from] osid_rbd::RbdError),
    #[error("controller: {0}")]
    Controller(#[from] osid_tasks::TaskError),
    #[error("simulator: {0}")]
    Sim(#[from] osid_sim::SimError),
    #[error("log: {0}")]
    Capture(#[from] osid_capture::CaptureError),
    #[error("{0}")]
    Other(String),
}

/// A scenario's text, kept to turn byte spans into line numbers.
#[derive(Debug, Clone)]
pub struct SourceFile {
    pub path: PathBuf,
    pub text: String,
}

impl SourceFile {
    /// 1-based line and column of a byte offset.
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        let off = offset.min(self.text.len());
        let before = &self.text[..off];
        let line = before.matches('\n').count() + 1;
        let col = before.rfind('\n').map(|i| off - i).unwrap_or(off + 1);
        (line, col)
    }

    pub fn error_at(&self, span: std::ops::Range<usize>, message: impl Into<String>) -> ScenarioError {
        let line = if span == (0..0) { 0 } else { self.line_col(span.start).0 };
        ScenarioError::Invalid { file: self.path.clone(), line, message: message.into() }
    }
}
