//! A YAML document as a tree of [`Node`]s that remember where they stand in the file.
//!
//! Every node keeps its [`Mark`] (1-based line and column), so that an error found while reading a
//! value, or later while validating it, can point at the exact place in the file. Anchors and
//! aliases are resolved while the tree is built; tags are ignored.

use yaml_rust2::parser::{Event, MarkedEventReceiver, Parser};
use yaml_rust2::scanner::{Marker, TScalarStyle};

/// A place in a text file: 1-based line and column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Mark {
    /// Line, counted from 1.
    pub line: usize,
    /// Column, counted from 1.
    pub col: usize,
}

/// What a [`Node`] holds.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// `~`, `null` or nothing at all.
    Null,
    /// A scalar; `plain` is false for quoted scalars, which are always text.
    Scalar {
        /// The scalar as written (quotes removed).
        text: String,
        /// Whether it was written unquoted, and so may be a number or a boolean.
        plain: bool,
    },
    /// A block or flow sequence.
    Seq(Vec<Node>),
    /// A mapping, in file order; keys are nodes too, so they keep their marks.
    Map(Vec<(Node, Node)>),
}

/// A YAML value and where it starts in the file.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    /// The value.
    pub value: Value,
    /// Where the value starts.
    pub mark: Mark,
}

impl Node {
    /// A node holding `value` at `mark`.
    pub fn new(value: Value, mark: Mark) -> Self {
        Self { value, mark }
    }

    /// Parses YAML text into a tree. An empty document is [`Value::Null`].
    ///
    /// ```
    /// use utilitor_core::scenario::{Node, Value};
    /// let root = Node::parse("robot:\n  mass: 9.0\n").unwrap();
    /// let mass = root.get("robot").unwrap().get("mass").unwrap();
    /// assert_eq!((mass.mark.line, mass.mark.col), (2, 9));
    /// assert_eq!(mass.value, Value::Scalar { text: "9.0".into(), plain: true });
    /// ```
    pub fn parse(text: &str) -> Result<Node, (Mark, String)> {
        let mut builder = Builder::default();
        Parser::new_from_str(text)
            .load(&mut builder, false)
            .map_err(|e| (mark_of(e.marker()), e.info().to_owned()))?;
        if let Some(err) = builder.error {
            return Err(err);
        }
        Ok(builder
            .root
            .unwrap_or_else(|| Node::new(Value::Null, Mark { line: 1, col: 1 })))
    }

    /// The value under `key` when this node is a mapping.
    pub fn get(&self, key: &str) -> Option<&Node> {
        self.entry(key).map(|(_, v)| v)
    }

    /// The key node and the value node under `key` when this node is a mapping.
    pub fn entry(&self, key: &str) -> Option<(&Node, &Node)> {
        match &self.value {
            Value::Map(entries) => entries
                .iter()
                .find(|(k, _)| k.as_str() == Some(key))
                .map(|(k, v)| (k, v)),
            _ => None,
        }
    }

    /// The scalar's text, quoted or not.
    pub fn as_str(&self) -> Option<&str> {
        match &self.value {
            Value::Scalar { text, .. } => Some(text),
            _ => None,
        }
    }

    /// Lays `over` on top of `self`: mapping keys of `over` replace or extend those of `self`,
    /// recursively; anything else in `over` replaces `self` whole. Used for presets, where the
    /// user's keys override the preset's and keep their own marks.
    pub fn merged(mut self, over: Node) -> Node {
        match (&mut self.value, over.value) {
            (Value::Map(base), Value::Map(top)) => {
                for (key, value) in top {
                    match base.iter_mut().find(|(k, _)| k.as_str() == key.as_str()) {
                        Some(slot) => {
                            let old = std::mem::replace(&mut slot.1, Node::new(Value::Null, Mark::default()));
                            *slot = (key, old.merged(value));
                        }
                        None => base.push((key, value)),
                    }
                }
                self.mark = over.mark;
                self
            }
            (_, value) => Node::new(value, over.mark),
        }
    }
}

fn mark_of(m: &Marker) -> Mark {
    Mark {
        line: m.line(),
        col: m.col() + 1,
    }
}

/// Builds the tree from the parser's events.
#[derive(Default)]
struct Builder {
    /// Open collections: the node being filled and, for mappings, a key waiting for its value.
    stack: Vec<(Node, Option<Node>)>,
    anchors: Vec<(usize, Node)>,
    /// Anchor ids of the open collections, parallel to `stack`.
    open_anchors: Vec<usize>,
    root: Option<Node>,
    error: Option<(Mark, String)>,
}

impl Builder {
    fn finish(&mut self, node: Node, anchor: usize) {
        if anchor > 0 {
            self.anchors.push((anchor, node.clone()));
        }
        match self.stack.last_mut() {
            None => {
                if self.root.is_none() {
                    self.root = Some(node);
                }
            }
            Some((parent, pending)) => match &mut parent.value {
                Value::Seq(items) => items.push(node),
                Value::Map(entries) => match pending.take() {
                    None => *pending = Some(node),
                    Some(key) => {
                        if entries
                            .iter()
                            .any(|(k, _)| k.as_str().is_some() && k.as_str() == key.as_str())
                        {
                            self.error.get_or_insert((
                                key.mark,
                                format!("duplicate key '{}'", key.as_str().unwrap_or_default()),
                            ));
                        }
                        entries.push((key, node));
                    }
                },
                _ => unreachable!("only collections are pushed on the stack"),
            },
        }
    }
}

impl MarkedEventReceiver for Builder {
    fn on_event(&mut self, ev: Event, marker: Marker) {
        let mark = mark_of(&marker);
        match ev {
            Event::Scalar(text, style, anchor, _) => {
                let plain = style == TScalarStyle::Plain;
                let value = if plain && matches!(text.as_str(), "" | "~" | "null" | "Null" | "NULL") {
                    Value::Null
                } else {
                    Value::Scalar { text, plain }
                };
                self.finish(Node::new(value, mark), anchor);
            }
            Event::SequenceStart(anchor, _) => {
                self.stack.push((Node::new(Value::Seq(Vec::new()), mark), None));
                self.open_anchors.push(anchor);
            }
            Event::MappingStart(anchor, _) => {
                self.stack.push((Node::new(Value::Map(Vec::new()), mark), None));
                self.open_anchors.push(anchor);
            }
            Event::SequenceEnd | Event::MappingEnd => {
                if let (Some((mut node, _)), Some(anchor)) = (self.stack.pop(), self.open_anchors.pop()) {
                    // A block mapping is reported once its first `:` is seen; it starts at its first key.
                    if let Value::Map(entries) = &node.value {
                        if let Some((key, _)) = entries.first() {
                            if (key.mark.line, key.mark.col) < (node.mark.line, node.mark.col) {
                                node.mark = key.mark;
                            }
                        }
                    }
                    self.finish(node, anchor);
                }
            }
            Event::Alias(id) => {
                let found = self
                    .anchors
                    .iter()
                    .rev()
                    .find(|(a, _)| *a == id)
                    .map(|(_, n)| n.clone());
                match found {
                    Some(mut node) => {
                        node.mark = mark;
                        self.finish(node, 0);
                    }
                    None => {
                        self.error.get_or_insert((mark, "unknown alias".into()));
                    }
                }
            }
            Event::Nothing | Event::StreamStart | Event::StreamEnd | Event::DocumentStart | Event::DocumentEnd => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn marks_point_at_keys_and_values() {
        let text = "a: 1\nb:\n  - x\n  - {c: 'q'}\n";
        let root = Node::parse(text).unwrap();
        let (key, value) = root.entry("b").unwrap();
        assert_eq!(key.mark, Mark { line: 2, col: 1 });
        let Value::Seq(items) = &value.value else {
            panic!("b is a sequence")
        };
        assert_eq!(items[0].mark, Mark { line: 3, col: 5 });
        let c = items[1].get("c").unwrap();
        assert_eq!(
            c.value,
            Value::Scalar {
                text: "q".into(),
                plain: false
            }
        );
        assert_eq!(c.mark, Mark { line: 4, col: 9 });
    }

    #[test]
    fn aliases_are_resolved_and_duplicates_rejected() {
        let root = Node::parse("a: &x {k: 2}\nb: *x\n").unwrap();
        assert_eq!(root.get("b").unwrap().get("k").unwrap().as_str(), Some("2"));
        let (mark, msg) = Node::parse("a: 1\na: 2\n").unwrap_err();
        assert_eq!(mark.line, 2);
        assert!(msg.contains("duplicate key 'a'"), "{msg}");
    }

    #[test]
    fn syntax_errors_have_a_place() {
        let (mark, _) = Node::parse("a: [1, 2\nb: 3\n").unwrap_err();
        assert!(mark.line >= 1);
    }

    #[test]
    fn merge_overrides_keys_recursively() {
        let base = Node::parse("m: {a: 1, b: 2}\nn: 3\n").unwrap();
        let top = Node::parse("m: {b: 5}\n").unwrap();
        let merged = base.merged(top);
        let m = merged.get("m").unwrap();
        assert_eq!(m.get("a").unwrap().as_str(), Some("1"));
        assert_eq!(m.get("b").unwrap().as_str(), Some("5"));
        assert_eq!(m.get("b").unwrap().mark.line, 1);
        assert_eq!(merged.get("n").unwrap().as_str(), Some("3"));
    }
}
