//! torch weight files (`.pth`): a ZIP container, a restricted pickle reader and writer.
//!
//! Upstream LENS saves `torch.save(model.state_dict())`; reading those files natively lets
//! eventlab run the published models, and writing the same format lets upstream run ours.

mod crc32;
pub mod pickle;
pub mod state_dict;
pub mod zip;

pub use state_dict::{
    encode_state_dict, parse_state_dict, read_state_dict, write_state_dict, StateDict, Tensor,
    WeightFault, WeightFileError,
};
