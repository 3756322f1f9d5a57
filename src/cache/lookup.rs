//! Lookup over the records: a bounding-volume hierarchy of their validity spheres, so that a
//! point query visits only the records that may cover it.

use super::record::Record;
use glam::Vec3;

#[derive(Clone, Copy, Debug)]
struct Node {
    min: Vec3,
    max: Vec3,
    /// Leaf: first record slot; inner: index of the right child (the left one follows).
    index: u32,
    /// Leaf: number of records (> 0); inner: 0.
    count: u32,
}

/// Records whose validity spheres (radius `accuracy × radius`) may contain a point.
#[derive(Clone, Debug, Default)]
pub struct RecordTree {
    nodes: Vec<Node>,
    /// Record indices in leaf order.
    order: Vec<u32>,
}

const LEAF_SIZE: usize = 4;

impl RecordTree {
    pub fn build(records: &[Record], accuracy: f32) -> RecordTree {
        let mut order: Vec<u32> = (0..records.len() as u32).collect();
        let mut nodes = Vec::with_capacity(2 * records.len() / LEAF_SIZE + 1);
        if !records.is_empty() {
            let bounds = |i: u32| {
                let r = &records[i as usize];
                let e = Vec3::splat(accuracy * r.max_radius());
                (r.position - e, r.position + e)
            };
            build_node(&mut nodes, &mut order, 0, &bounds, records);
        }
        RecordTree { nodes, order }
    }

    /// Call `visit` with every record whose box contains `x`, and possibly others of the same
    /// leaf (callers test each record's validity).
    #[inline]
    pub fn for_each_near(&self, x: Vec3, mut visit: impl FnMut(u32)) {
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = [0u32; 64];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let node = &self.nodes[stack[top] as usize];
            if x.cmplt(node.min).any() || x.cmpgt(node.max).any() {
                continue;
            }
            if node.count > 0 {
                for &i in &self.order[node.index as usize..(node.index + node.count) as usize] {
                    visit(i);
                }
            } else {
                let this = stack[top];
                stack[top] = this + 1;
                stack[top + 1] = node.index;
                top += 2;
            }
        }
    }
}

fn build_node(
    nodes: &mut Vec<Node>,
    order: &mut [u32],
    first: u32,
    bounds: &impl Fn(u32) -> (Vec3, Vec3),
    records: &[Record],
) -> u32 {
    let (mut min, mut max) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for &i in order.iter() {
        let (a, b) = bounds(i);
        min = min.min(a);
        max = max.max(b);
    }
    let me = nodes.len() as u32;
    nodes.push(Node { min, max, index: first, count: order.len() as u32 });
    if order.len() <= LEAF_SIZE {
        return me;
    }
    // Median split of the record centres along the widest axis of their bounds.
    let ext = max - min;
    let axis = if ext.x >= ext.y && ext.x >= ext.z {
        0
    } else if ext.y >= ext.z {
        1
    } else {
        2
    };
    let mid = order.len() / 2;
    order.select_nth_unstable_by(mid, |a, b| {
        let pa = records[*a as usize].position[axis];
        let pb = records[*b as usize].position[axis];
        pa.total_cmp(&pb).then(a.cmp(b))
    });
    let (left, right) = order.split_at_mut(mid);
    build_node(nodes, left, first, bounds, records);
    let r = build_node(nodes, right, first + mid as u32, bounds, records);
    nodes[me as usize].index = r;
    nodes[me as usize].count = 0;
    me
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_every_record_whose_box_holds_the_point() {
        let records: Vec<Record> = (0..200)
            .map(|i| {
                let t = i as f32;
                let p = Vec3::new((t * 0.37).sin() * 5.0, (t * 0.11).cos() * 5.0, (t * 0.07) % 3.0);
                Record { irradiance: Vec3::ONE, ..Record::isotropic(p, Vec3::Z, 0.5 + (i % 7) as f32 * 0.3, 1) }
            })
            .collect();
        let tree = RecordTree::build(&records, 0.5);
        for q in 0..100 {
            let x = Vec3::new((q as f32 * 0.9).sin() * 5.0, (q as f32 * 0.4).cos() * 5.0, (q % 3) as f32);
            let mut found = Vec::new();
            tree.for_each_near(x, |i| found.push(i));
            found.sort();
            let brute: Vec<u32> = (0..records.len() as u32)
                .filter(|&i| {
                    let r = &records[i as usize];
                    ((x - r.position).abs().max_element()) <= 0.5 * r.max_radius()
                })
                .collect();
            assert!(brute.iter().all(|i| found.contains(i)), "query {q}: {found:?} misses some of {brute:?}");
            assert!(found.len() <= brute.len() + 3 * LEAF_SIZE, "query {q}: visits {} records", found.len());
        }
    }
}
