/// Error reading a modelDescription.xml.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    #[error("modelDescription.xml: {0}")]
    Invalid(String),
}
