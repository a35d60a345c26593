pub use fullcar_core::*;
