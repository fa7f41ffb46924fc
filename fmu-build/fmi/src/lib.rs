//! The FMI boundary: C types, the panic boundary, the call-sequence table and the model description.
