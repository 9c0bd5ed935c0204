//! Small DOM helpers for the page: text of read-outs, the note line, the error banner.

use wasm_bindgen::prelude::*;

/// The browser window.
pub fn window() -> Result<web_sys::Window, JsValue> {
    web_sys::window().ok_or_else(|| JsValue::from_str("no window"))
}

/// The page.
pub fn document() -> Result<web_sys::Document, JsValue> {
    window()?
        .document()
        .ok_or_else(|| JsValue::from_str("no document"))
}

/// Set the text of the element with id `id` (if the page has one).
pub fn set_text(id: &str, text: &str) {
    if let Some(el) = document().ok().and_then(|d| d.get_element_by_id(id)) {
        el.set_text_content(Some(text));
    }
}

/// Show the outcome of an edit in the note line: empty when it worked, the reason when refused.
pub fn report<T>(result: &crate::Result<T>) {
    match result {
        Ok(_) => set_text("dragnote", ""),
        Err(e) => set_text("dragnote", &e.to_string()),
    }
}

/// Show a message in the page's error banner (and keep it there).
pub fn show_error(message: &str) {
    if let Some(el) = document().ok().and_then(|d| d.get_element_by_id("error")) {
        el.set_text_content(Some(message));
        if let Err(e) = el.remove_attribute("hidden") {
            log::warn!("could not show the error banner: {e:?}");
        }
    }
}

/// Milliseconds since the page loaded.
pub fn now_ms() -> f64 {
    web_sys::window()
        .and_then(|w| w.performance())
        .map_or(0.0, |p| p.now())
}

/// A library error as a JS value.
pub fn js_err(e: crate::Error) -> JsValue {
    JsValue::from_str(&e.to_string())
}
