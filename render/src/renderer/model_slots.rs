//! The renderer's uploaded models by [`ModelId`]: removing one frees its GPU buffers and
//! textures (wgpu releases them when the last handle drops) and leaves a hole the next
//! upload reuses, so an app that replaces avatars does not grow GPU memory.

use super::Renderer;
use crate::frame_data::ModelId;
use crate::model::GpuModel;

/// Uploaded models; an id stays valid until its model is removed.
#[derive(Default)]
pub(super) struct ModelSlots {
    slots: Vec<Option<GpuModel>>,
}

impl ModelSlots {
    /// Stores a model in the first free slot.
    pub(super) fn insert(&mut self, model: GpuModel) -> ModelId {
        match self.slots.iter().position(Option::is_none) {
            Some(free) => {
                self.slots[free] = Some(model);
                ModelId(free)
            }
            None => {
                self.slots.push(Some(model));
                ModelId(self.slots.len() - 1)
            }
        }
    }

    /// The model in slot `index`, if it holds one.
    pub(super) fn get(&self, index: usize) -> Option<&GpuModel> {
        self.slots.get(index).and_then(Option::as_ref)
    }

    /// See [`ModelSlots::get`].
    pub(super) fn get_mut(&mut self, index: usize) -> Option<&mut GpuModel> {
        self.slots.get_mut(index).and_then(Option::as_mut)
    }

    /// Number of slots, free ones included (the bound of every index).
    pub(super) fn len(&self) -> usize {
        self.slots.len()
    }
}

impl Renderer {
    /// Frees a model uploaded with [`Renderer::add_model`]; `false` if `id` held none
    /// (already removed). Its id may be handed out again by a later upload; frames that
    /// still name it draw nothing for it.
    pub fn remove_model(&mut self, id: ModelId) -> bool {
        self.models
            .slots
            .get_mut(id.0)
            .and_then(Option::take)
            .is_some()
    }

    /// How many models are uploaded.
    pub fn model_count(&self) -> usize {
        self.models.slots.iter().flatten().count()
    }
}
