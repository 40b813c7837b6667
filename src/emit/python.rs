//! TEMPORARY stub until the Python writer lands (formats-python branch).
use crate::number::NumberStyle;
use crate::timeline::Timeline;
#[derive(Clone, Copy)]
pub enum PythonExport {
    Bezier,
    Simplified,
}
#[derive(Clone, Copy)]
pub enum Runtime {
    Naoqi,
    Qi,
    None,
}
pub struct PythonOptions {
    pub export: PythonExport,
    pub numbers: NumberStyle,
    pub runtime: Runtime,
    pub comments: Vec<String>,
}
#[derive(Debug, thiserror::Error)]
pub enum PythonError {
    #[error("stub")]
    Stub,
}
impl From<PythonError> for crate::error::Error {
    fn from(e: PythonError) -> Self {
        crate::error::Error::Invalid { location: None, message: e.to_string() }
    }
}
pub fn write(timeline: &Timeline, options: &PythonOptions) -> Result<String, PythonError> {
    let _ = (options.export as u8, options.runtime as u8, &options.comments, options.numbers);
    let mut s = String::from("# Choregraphe bezier export in Python.\n");
    for c in &timeline.curves {
        s.push_str(&format!("names.append(\"{}\")\n", c.joint));
    }
    Ok(s)
}
