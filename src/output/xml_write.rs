//! # Writing XML metadata: SICD and CPHD
//!
//! Indented elements, leaves with Rust's shortest round-trip numbers (a reader gets the f64
//! that was computed), XYZ triples, and the NGA polynomials (`Coef` with `exponent1/2`
//! attributes) and `Parameter` entries that SICD and CPHD share.

use nalgebra::Vector3;
use std::fmt::Write;

/// An indented XML document being written.
#[derive(Debug, Default)]
pub struct Xml {
    pub text: String,
    depth: usize,
}

impl Xml {
    pub fn open(&mut self, tag: &str, attrs: &str) {
        let pad = "  ".repeat(self.depth);
        let _ = writeln!(self.text, "{pad}<{tag}{attrs}>");
        self.depth += 1;
    }
    pub fn close(&mut self, tag: &str) {
        self.depth -= 1;
        let pad = "  ".repeat(self.depth);
        let _ = writeln!(self.text, "{pad}</{tag}>");
    }
    pub fn leaf(&mut self, tag: &str, value: impl std::fmt::Display) {
        self.leaf_attr(tag, "", value);
    }
    pub fn leaf_attr(&mut self, tag: &str, attrs: &str, value: impl std::fmt::Display) {
        let pad = "  ".repeat(self.depth);
        let v = escape(&value.to_string());
        let _ = writeln!(self.text, "{pad}<{tag}{attrs}>{v}</{tag}>");
    }
    pub fn xyz(&mut self, tag: &str, v: &Vector3<f64>) {
        self.open(tag, "");
        self.leaf("X", v.x);
        self.leaf("Y", v.y);
        self.leaf("Z", v.z);
        self.close(tag);
    }
    pub fn poly1(&mut self, tag: &str, coefs: &[f64]) {
        self.open(tag, &format!(" order1=\"{}\"", coefs.len() - 1));
        for (i, c) in coefs.iter().enumerate() {
            self.leaf_attr("Coef", &format!(" exponent1=\"{i}\""), c);
        }
        self.close(tag);
    }
    /// `coefs[i][j]` multiplies `x^i y^j`.
    pub fn poly2(&mut self, tag: &str, coefs: &[&[f64]]) {
        let o2 = coefs.iter().map(|r| r.len()).max().unwrap_or(1) - 1;
        self.open(
            tag,
            &format!(" order1=\"{}\" order2=\"{o2}\"", coefs.len() - 1),
        );
        for (i, row) in coefs.iter().enumerate() {
            for (j, c) in row.iter().enumerate() {
                let a = format!(" exponent1=\"{i}\" exponent2=\"{j}\"");
                self.leaf_attr("Coef", &a, c);
            }
        }
        self.close(tag);
    }
    /// The collection's identity, common to SICD's `CollectionInfo` and CPHD's
    /// `CollectionID`: collector, core name, a monostatic stripmap, unclassified.
    pub fn collection_identity(&mut self, core_name: &str) {
        self.leaf("CollectorName", "sarmoco");
        self.leaf("CoreName", core_name);
        self.leaf("CollectType", "MONOSTATIC");
        self.open("RadarMode", "");
        self.leaf("ModeType", "STRIPMAP");
        self.close("RadarMode");
        self.leaf("Classification", "UNCLASSIFIED");
    }
    pub fn param(&mut self, name: &str, value: impl std::fmt::Display) {
        self.leaf_attr("Parameter", &format!(" name=\"{}\"", escape(name)), value);
    }
}

/// XML character escaping for text and attribute values.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}
