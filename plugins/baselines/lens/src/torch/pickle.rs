//! A minimal pickle reader for torch state dicts (`data.pkl` inside a `.pth` archive).
//!
//! Why not a general unpickler: a state dict needs only about forty opcodes (protocols 2 to
//! 4), a handful of constructors (`collections.OrderedDict`,
//! `torch._utils._rebuild_tensor_v2`, `_rebuild_parameter`) and torch's persistent-id
//! storage references. Anything else — arbitrary classes, `__reduce__` calls to other
//! callables — is refused with the opcode's byte offset: a weight file never needs it, and
//! a reader that executes nothing cannot be abused by a hostile file.
//!
//! Containers that pickle mutates after creating them (dicts, lists) live in an arena and
//! are referenced by index, so memo references see later `SETITEMS`/`APPENDS` exactly as
//! Python would.

use std::collections::HashMap;

/// A defect in the pickle stream, at a byte offset of `data.pkl`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("byte {offset}: {reason}")]
pub struct PickleError {
    /// Byte offset of the offending opcode within the pickle.
    pub offset: u64,
    /// What is wrong.
    pub reason: String,
}

/// Element type of a torch storage, from its legacy class name (`torch.FloatStorage`, ...).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StorageDtype {
    /// `torch.FloatStorage`: little-endian f32.
    F32,
    /// `torch.DoubleStorage`: f64.
    F64,
    /// `torch.HalfStorage`: IEEE binary16.
    F16,
}

impl StorageDtype {
    /// Bytes per element.
    pub fn size(self) -> usize {
        match self {
            Self::F32 => 4,
            Self::F64 => 8,
            Self::F16 => 2,
        }
    }
}

/// A persistent-id storage reference: `('storage', torch.FloatStorage, '0', 'cpu', numel)`.
#[derive(Debug, Clone, PartialEq)]
pub struct StorageRef {
    /// Element type.
    pub dtype: StorageDtype,
    /// Record name under `data/` in the archive.
    pub key: String,
    /// Number of elements in the storage.
    pub numel: u64,
}

/// A tensor view over a storage.
#[derive(Debug, Clone, PartialEq)]
pub struct TensorRef {
    /// The storage.
    pub storage: StorageRef,
    /// Offset in elements.
    pub offset: u64,
    /// Shape.
    pub size: Vec<u64>,
    /// Strides in elements.
    pub stride: Vec<u64>,
}

/// A value on the pickle machine's stack.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// `None`.
    None,
    /// A bool.
    Bool(bool),
    /// An integer that fits in i64.
    Int(i64),
    /// A float.
    Float(f64),
    /// A str.
    Str(String),
    /// A bytes object.
    Bytes(Vec<u8>),
    /// A tuple.
    Tuple(Vec<Value>),
    /// A module-level name (`GLOBAL`).
    Global {
        /// Module.
        module: String,
        /// Name in the module.
        name: String,
    },
    /// A mutable container in the arena.
    Obj(usize),
    /// A storage reference.
    Storage(StorageRef),
    /// A tensor.
    Tensor(TensorRef),
}

/// A mutable container.
#[derive(Debug, Clone, PartialEq)]
pub enum Object {
    /// A list.
    List(Vec<Value>),
    /// A dict or `OrderedDict`, insertion-ordered.
    Dict(Vec<(Value, Value)>),
}

/// The result of unpickling: the root value and the containers it refers to.
#[derive(Debug)]
pub struct Unpickled {
    /// The value `STOP` returned.
    pub root: Value,
    /// Containers referenced by [`Value::Obj`].
    pub arena: Vec<Object>,
}

impl Unpickled {
    /// The items of `v` if it is a dict.
    pub fn dict_items(&self, v: &Value) -> Option<&[(Value, Value)]> {
        match v {
            Value::Obj(i) => match self.arena.get(*i) {
                Some(Object::Dict(items)) => Some(items),
                _ => None,
            },
            _ => None,
        }
    }
}

enum Slot {
    Mark,
    V(Value),
}

struct Machine<'a> {
    data: &'a [u8],
    pos: usize,
    op_at: usize,
    stack: Vec<Slot>,
    memo: HashMap<u64, Value>,
    arena: Vec<Object>,
}

/// Unpickles `data`.
pub fn unpickle(data: &[u8]) -> Result<Unpickled, PickleError> {
    let mut m = Machine {
        data,
        pos: 0,
        op_at: 0,
        stack: Vec::new(),
        memo: HashMap::new(),
        arena: Vec::new(),
    };
    let root = m.run()?;
    Ok(Unpickled {
        root,
        arena: m.arena,
    })
}

impl Machine<'_> {
    fn fail<T>(&self, reason: impl Into<String>) -> Result<T, PickleError> {
        Err(PickleError {
            offset: self.op_at as u64,
            reason: reason.into(),
        })
    }

    fn take(&mut self, n: usize) -> Result<&[u8], PickleError> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.data.len());
        match end {
            Some(end) => {
                let s = &self.data[self.pos..end];
                self.pos = end;
                Ok(s)
            }
            None => self.fail(format!(
                "operand of {n} bytes runs past the end of the pickle"
            )),
        }
    }

    fn u8(&mut self) -> Result<u8, PickleError> {
        Ok(self.take(1)?[0])
    }
    fn u16(&mut self) -> Result<u16, PickleError> {
        let b = self.take(2)?;
        Ok(u16::from_le_bytes([b[0], b[1]]))
    }
    fn u32(&mut self) -> Result<u32, PickleError> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
    fn u64(&mut self) -> Result<u64, PickleError> {
        let b = self.take(8)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(u64::from_le_bytes(a))
    }
    fn len_u64(&mut self, n: u64) -> Result<usize, PickleError> {
        match usize::try_from(n) {
            Ok(v) => Ok(v),
            Err(_) => self.fail(format!("length {n} is too large")),
        }
    }
    fn line(&mut self) -> Result<String, PickleError> {
        let rest = &self.data[self.pos..];
        let Some(nl) = rest.iter().position(|&b| b == b'\n') else {
            return self.fail("GLOBAL operand is not newline-terminated");
        };
        let s = match std::str::from_utf8(&rest[..nl]) {
            Ok(s) => s.to_string(),
            Err(_) => return self.fail("GLOBAL operand is not UTF-8"),
        };
        self.pos += nl + 1;
        Ok(s)
    }
    fn text(&mut self, n: usize) -> Result<Value, PickleError> {
        let b = self.take(n)?.to_vec();
        match String::from_utf8(b) {
            Ok(s) => Ok(Value::Str(s)),
            Err(_) => self.fail("string is not valid UTF-8"),
        }
    }

    fn push(&mut self, v: Value) {
        self.stack.push(Slot::V(v));
    }
    fn pop(&mut self) -> Result<Value, PickleError> {
        match self.stack.pop() {
            Some(Slot::V(v)) => Ok(v),
            Some(Slot::Mark) => self.fail("expected a value, found a MARK"),
            None => self.fail("stack underflow"),
        }
    }
    fn top(&mut self) -> Result<&mut Value, PickleError> {
        match self.stack.last_mut() {
            Some(Slot::V(v)) => Ok(v),
            _ => Err(PickleError {
                offset: self.op_at as u64,
                reason: "expected a value on the stack".into(),
            }),
        }
    }
    fn pop_to_mark(&mut self) -> Result<Vec<Value>, PickleError> {
        let Some(mark) = self.stack.iter().rposition(|s| matches!(s, Slot::Mark)) else {
            return self.fail("no MARK on the stack");
        };
        let items = self.stack.split_off(mark + 1);
        self.stack.pop();
        Ok(items
            .into_iter()
            .map(|s| match s {
                Slot::V(v) => v,
                Slot::Mark => Value::None, // unreachable: `mark` is the last MARK
            })
            .collect())
    }
    fn memo_put(&mut self, key: u64) -> Result<(), PickleError> {
        let v = self.top()?.clone();
        self.memo.insert(key, v);
        Ok(())
    }
    fn memo_get(&mut self, key: u64) -> Result<(), PickleError> {
        match self.memo.get(&key) {
            Some(v) => {
                let v = v.clone();
                self.push(v);
                Ok(())
            }
            None => self.fail(format!("memo key {key} was never stored")),
        }
    }
    fn new_obj(&mut self, o: Object) -> Value {
        self.arena.push(o);
        Value::Obj(self.arena.len() - 1)
    }
    fn container_at(&mut self, below: usize) -> Result<usize, PickleError> {
        let idx = self.stack.len().checked_sub(below + 1);
        match idx.and_then(|i| self.stack.get(i)) {
            Some(Slot::V(Value::Obj(i))) => Ok(*i),
            _ => self.fail("expected a dict or list under the items"),
        }
    }
    fn set_items(&mut self, items: Vec<Value>) -> Result<(), PickleError> {
        if !items.len().is_multiple_of(2) {
            return self.fail("odd number of items for SETITEMS");
        }
        let i = self.container_at(0)?;
        let Some(Object::Dict(d)) = self.arena.get_mut(i) else {
            return self.fail("SETITEM(S) on something that is not a dict");
        };
        let mut it = items.into_iter();
        while let (Some(k), Some(v)) = (it.next(), it.next()) {
            if let Some(slot) = d.iter_mut().find(|(ek, _)| *ek == k) {
                slot.1 = v;
            } else {
                d.push((k, v));
            }
        }
        Ok(())
    }
    fn append(&mut self, items: Vec<Value>) -> Result<(), PickleError> {
        let i = self.container_at(0)?;
        match self.arena.get_mut(i) {
            Some(Object::List(l)) => {
                l.extend(items);
                Ok(())
            }
            _ => self.fail("APPEND(S) on something that is not a list"),
        }
    }

    fn run(&mut self) -> Result<Value, PickleError> {
        loop {
            self.op_at = self.pos;
            let op = match self.data.get(self.pos) {
                Some(&b) => b,
                None => return self.fail("pickle ends without STOP"),
            };
            self.pos += 1;
            match op {
                0x80 => {
                    let proto = self.u8()?;
                    if proto > 5 {
                        return self.fail(format!(
                            "pickle protocol {proto} is not supported (at most 5)"
                        ));
                    }
                }
                0x95 => {
                    self.u64()?; // FRAME: a length hint only
                }
                b'.' => return self.pop(),
                b'(' => self.stack.push(Slot::Mark),
                b')' => self.push(Value::Tuple(Vec::new())),
                b't' => {
                    let items = self.pop_to_mark()?;
                    self.push(Value::Tuple(items));
                }
                0x85..=0x87 => {
                    let n = usize::from(op - 0x84);
                    let mut items = Vec::with_capacity(n);
                    for _ in 0..n {
                        items.push(self.pop()?);
                    }
                    items.reverse();
                    self.push(Value::Tuple(items));
                }
                b']' => {
                    let v = self.new_obj(Object::List(Vec::new()));
                    self.push(v);
                }
                b'l' => {
                    let items = self.pop_to_mark()?;
                    let v = self.new_obj(Object::List(items));
                    self.push(v);
                }
                b'a' => {
                    let v = self.pop()?;
                    self.append(vec![v])?;
                }
                b'e' => {
                    let items = self.pop_to_mark()?;
                    self.append(items)?;
                }
                b'}' => {
                    let v = self.new_obj(Object::Dict(Vec::new()));
                    self.push(v);
                }
                b'd' => {
                    let items = self.pop_to_mark()?;
                    let v = self.new_obj(Object::Dict(Vec::new()));
                    self.push(v);
                    self.set_items(items)?;
                }
                b's' => {
                    let v = self.pop()?;
                    let k = self.pop()?;
                    self.set_items(vec![k, v])?;
                }
                b'u' => {
                    let items = self.pop_to_mark()?;
                    self.set_items(items)?;
                }
                b'N' => self.push(Value::None),
                0x88 => self.push(Value::Bool(true)),
                0x89 => self.push(Value::Bool(false)),
                b'K' => {
                    let v = self.u8()?;
                    self.push(Value::Int(i64::from(v)));
                }
                b'M' => {
                    let v = self.u16()?;
                    self.push(Value::Int(i64::from(v)));
                }
                b'J' => {
                    let v = self.u32()? as i32;
                    self.push(Value::Int(i64::from(v)));
                }
                0x8a => {
                    let n = usize::from(self.u8()?);
                    if n > 8 {
                        return self.fail(format!("LONG1 of {n} bytes does not fit in 64 bits"));
                    }
                    let b = self.take(n)?;
                    let mut a = if b.last().is_some_and(|&x| x & 0x80 != 0) {
                        [0xFF; 8]
                    } else {
                        [0; 8]
                    };
                    a[..n].copy_from_slice(b);
                    self.push(Value::Int(i64::from_le_bytes(a)));
                }
                b'G' => {
                    let b = self.take(8)?;
                    let mut a = [0u8; 8];
                    a.copy_from_slice(b);
                    self.push(Value::Float(f64::from_be_bytes(a)));
                }
                b'X' => {
                    let n = self.u32()? as usize;
                    let v = self.text(n)?;
                    self.push(v);
                }
                0x8c => {
                    let n = usize::from(self.u8()?);
                    let v = self.text(n)?;
                    self.push(v);
                }
                0x8d => {
                    let n = self.u64()?;
                    let n = self.len_u64(n)?;
                    let v = self.text(n)?;
                    self.push(v);
                }
                b'U' => {
                    let n = usize::from(self.u8()?);
                    let v = self.text(n)?;
                    self.push(v);
                }
                b'T' => {
                    let n = self.u32()? as usize;
                    let v = self.text(n)?;
                    self.push(v);
                }
                b'C' => {
                    let n = usize::from(self.u8()?);
                    let b = self.take(n)?.to_vec();
                    self.push(Value::Bytes(b));
                }
                b'B' => {
                    let n = self.u32()? as usize;
                    let b = self.take(n)?.to_vec();
                    self.push(Value::Bytes(b));
                }
                b'c' => {
                    let module = self.line()?;
                    let name = self.line()?;
                    self.push(Value::Global { module, name });
                }
                0x93 => {
                    let name = self.pop()?;
                    let module = self.pop()?;
                    match (module, name) {
                        (Value::Str(module), Value::Str(name)) => {
                            self.push(Value::Global { module, name })
                        }
                        _ => return self.fail("STACK_GLOBAL needs two strings"),
                    }
                }
                b'q' => {
                    let k = self.u8()?;
                    self.memo_put(u64::from(k))?;
                }
                b'r' => {
                    let k = self.u32()?;
                    self.memo_put(u64::from(k))?;
                }
                0x94 => {
                    let k = self.memo.len() as u64;
                    self.memo_put(k)?;
                }
                b'h' => {
                    let k = self.u8()?;
                    self.memo_get(u64::from(k))?;
                }
                b'j' => {
                    let k = self.u32()?;
                    self.memo_get(u64::from(k))?;
                }
                b'0' => {
                    self.stack.pop();
                }
                b'1' => {
                    self.pop_to_mark()?;
                }
                b'2' => {
                    let v = self.top()?.clone();
                    self.push(v);
                }
                b'Q' => {
                    let pid = self.pop()?;
                    let v = self.persistent_load(pid)?;
                    self.push(v);
                }
                b'R' => {
                    let args = self.pop()?;
                    let func = self.pop()?;
                    let v = self.reduce(func, args)?;
                    self.push(v);
                }
                b'b' => {
                    let _state = self.pop()?;
                    // torch attaches `_metadata` (module versions) to the state dict and may
                    // set attributes on tensors; neither changes the numbers.
                    match self.top()? {
                        Value::Obj(_) | Value::Tensor(_) => {}
                        other => {
                            let what = format!("{other:?}");
                            return self.fail(format!("BUILD on an unsupported object {what}"));
                        }
                    }
                }
                other => {
                    return self.fail(format!(
                    "unsupported pickle opcode 0x{other:02x} (a torch state dict does not need it)"
                ))
                }
            }
        }
    }

    fn persistent_load(&mut self, pid: Value) -> Result<Value, PickleError> {
        let Value::Tuple(items) = pid else {
            return self.fail("persistent id is not a tuple");
        };
        match items.as_slice() {
            [Value::Str(tag), Value::Global { module, name }, Value::Str(key), Value::Str(_location), Value::Int(numel)]
                if tag == "storage" =>
            {
                let dtype = match (module.as_str(), name.as_str()) {
                    ("torch", "FloatStorage") => StorageDtype::F32,
                    ("torch", "DoubleStorage") => StorageDtype::F64,
                    ("torch", "HalfStorage") => StorageDtype::F16,
                    _ => return self.fail(format!("storage type {module}.{name} is not supported (float32, float64 or float16 only)")),
                };
                if *numel < 0 {
                    return self.fail("negative storage size");
                }
                Ok(Value::Storage(StorageRef {
                    dtype,
                    key: key.clone(),
                    numel: *numel as u64,
                }))
            }
            _ => self.fail(format!("unsupported persistent id {items:?}")),
        }
    }

    fn reduce(&mut self, func: Value, args: Value) -> Result<Value, PickleError> {
        let Value::Global { module, name } = func else {
            return self.fail("REDUCE on something that is not a global");
        };
        let Value::Tuple(args) = args else {
            return self.fail("REDUCE arguments are not a tuple");
        };
        match (module.as_str(), name.as_str()) {
            ("collections", "OrderedDict") if args.is_empty() => Ok(self.new_obj(Object::Dict(Vec::new()))),
            ("torch._utils", "_rebuild_tensor_v2" | "_rebuild_tensor") => {
                let (Some(Value::Storage(storage)), Some(Value::Int(offset)), Some(Value::Tuple(size)), Some(Value::Tuple(stride))) =
                    (args.first(), args.get(1), args.get(2), args.get(3))
                else {
                    return self.fail(format!("{name} arguments are not (storage, offset, size, stride, ...)"));
                };
                let ints = |t: &[Value]| -> Option<Vec<u64>> {
                    t.iter().map(|v| if let Value::Int(i) = v { u64::try_from(*i).ok() } else { None }).collect()
                };
                let (Some(size), Some(stride), Ok(offset)) = (ints(size), ints(stride), u64::try_from(*offset)) else {
                    return self.fail(format!("{name}: size, stride and offset must be non-negative integers"));
                };
                if size.len() != stride.len() {
                    return self.fail(format!("{name}: size has {} dimensions but stride {}", size.len(), stride.len()));
                }
                Ok(Value::Tensor(TensorRef { storage: storage.clone(), offset, size, stride }))
            }
            ("torch._utils", "_rebuild_parameter" | "_rebuild_parameter_with_state") => match args.into_iter().next() {
                Some(t @ Value::Tensor(_)) => Ok(t),
                _ => self.fail(format!("{name}: first argument is not a tensor")),
            },
            _ => self.fail(format!(
                "refusing to call {module}.{name}: only OrderedDict and torch tensor constructors are supported"
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn memo_sees_later_mutation() {
        // d = {}; memo[0] = d; d['a'] = 1; return (d, memo[0]) — both the same dict.
        let p = b"\x80\x02}q\x00X\x01\x00\x00\x00aK\x01sh\x00\x86.";
        let u = unpickle(p).unwrap();
        let Value::Tuple(t) = &u.root else { panic!() };
        assert_eq!(t[0], t[1]);
        assert_eq!(
            u.dict_items(&t[0]).unwrap(),
            &[(Value::Str("a".into()), Value::Int(1))]
        );
    }

    #[test]
    fn integers_and_floats() {
        let p = b"\x80\x02(K\xffM\x00\x01J\xfe\xff\xff\xff\x8a\x02\x00\x80G?\xf0\x00\x00\x00\x00\x00\x00t.";
        let u = unpickle(p).unwrap();
        assert_eq!(
            u.root,
            Value::Tuple(vec![
                Value::Int(255),
                Value::Int(256),
                Value::Int(-2),
                Value::Int(-32768),
                Value::Float(1.0)
            ])
        );
    }

    #[test]
    fn arbitrary_callables_are_refused_with_offset() {
        let p = b"\x80\x02cos\nsystem\nX\x02\x00\x00\x00ls\x85R.";
        let e = unpickle(p).unwrap_err();
        assert!(e.reason.contains("os.system"), "{e}");
        assert_eq!(e.offset, 21);
    }

    #[test]
    fn truncation_and_unknown_opcodes_are_errors() {
        assert!(unpickle(b"\x80\x02X\x10\x00\x00\x00ab")
            .unwrap_err()
            .reason
            .contains("past the end"));
        assert!(unpickle(b"\x80\x02K\x01")
            .unwrap_err()
            .reason
            .contains("without STOP"));
        let e = unpickle(b"\x80\x02\xff.").unwrap_err();
        assert_eq!(e.offset, 2);
        assert!(e.reason.contains("0xff"));
    }
}
