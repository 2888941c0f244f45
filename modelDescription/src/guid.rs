//! Content-derived GUID.
//!
//! FMI only requires that the GUID changes whenever the model description changes in a way
//! that makes binary and XML incompatible. Hashing the content gives that for free and makes
//! the GUID reproducible: the same source always yields the same GUID, so the binary, which
//! compiles the GUID in, and the XML, which is written from the same [`ModelDescription`],
//! cannot disagree. The hash excludes the `guid` itself (it would be circular),
//! `generationDateAndTime` (a rebuild of the same model must not change it) and
//! `generationTool` (it carries the build id of the model's maths, which changes with every
//! edit of that code; the GUID is tied to the interface: variables, capabilities, defaults).
//!
//! The hash is a name-based UUID (version 5, SHA-1) over the XML written by
//! [`ModelDescription::to_xml`] with those two attributes blanked, in a namespace of this
//! project, so that equal XML of another tool's namespace cannot collide by construction.

use uuid::Uuid;

use crate::ModelDescription;

/// The UUID namespace of GUIDs derived by this crate.
const NAMESPACE: Uuid = uuid::uuid!("67422ebb-56ac-4e42-abf8-fe13e0f9f126");

impl ModelDescription {
    /// The GUID derived from the content, `{xxxxxxxx-xxxx-5xxx-xxxx-xxxxxxxxxxxx}` (lower-case
    /// hex in braces, the usual FMI style). Independent of the current `guid`,
    /// `generation_date_and_time` and `generation_tool`.
    pub fn content_guid(&self) -> String {
        let mut blank = self.clone();
        blank.guid = String::new();
        blank.generation_date_and_time = None;
        blank.generation_tool = None;
        content_uuid(&blank.to_xml())
    }

    /// The same description with `guid` set to [`ModelDescription::content_guid`].
    pub fn with_content_guid(mut self) -> Self {
        self.guid = self.content_guid();
        self
    }
}

/// The name-based UUID of a description's text, `{xxxxxxxx-xxxx-5xxx-xxxx-xxxxxxxxxxxx}`: the
/// FMI 2.0 GUID and the FMI 3.0 instantiation token alike, each over its own text.
pub(crate) fn content_uuid(xml: &str) -> String {
    let uuid = Uuid::new_v5(&NAMESPACE, xml.as_bytes());
    format!("{{{}}}", uuid.hyphenated())
}

#[cfg(test)]
mod tests {
    use crate::test_support::rich_model;
    use crate::VariableType;

    #[test]
    fn guid_has_fmi_format_and_is_name_based() {
        let guid = rich_model().content_guid();
        assert_eq!(guid.len(), 38, "{guid}");
        assert!(guid.starts_with('{') && guid.ends_with('}'), "{guid}");
        let uuid = uuid::Uuid::parse_str(&guid[1..37]).unwrap();
        assert_eq!(uuid.get_version_num(), 5);
        assert_eq!(guid, guid.to_lowercase());
    }

    #[test]
    fn same_content_gives_same_guid() {
        assert_eq!(rich_model().content_guid(), rich_model().content_guid());
    }

    #[test]
    fn guid_ignores_guid_generation_date_and_tool() {
        let base = rich_model().content_guid();
        let mut md = rich_model();
        md.guid = "{something else}".into();
        md.generation_date_and_time = Some("1999-12-31T23:59:59Z".into());
        assert_eq!(md.content_guid(), base);
        md.generation_date_and_time = None;
        assert_eq!(md.content_guid(), base);
        md.generation_tool = Some("another build of the maths".into());
        assert_eq!(md.content_guid(), base);
    }

    #[test]
    fn guid_changes_with_start_value_and_description() {
        let base = rich_model().content_guid();

        let mut md = rich_model();
        if let VariableType::Real { start, .. } = &mut md.model_variables[1].ty {
            *start = Some(0.15915494309189536);
        }
        assert_ne!(md.content_guid(), base);

        let mut md = rich_model();
        md.model_variables[2].description = Some("changed".into());
        assert_ne!(md.content_guid(), base);

        let mut md = rich_model();
        md.model_name = "Other".into();
        assert_ne!(md.content_guid(), base);
    }

    #[test]
    fn with_content_guid_sets_the_guid_and_survives_the_round_trip() {
        let md = rich_model().with_content_guid();
        assert_eq!(md.guid, rich_model().content_guid());
        let back = crate::ModelDescription::from_xml(&md.to_xml()).unwrap();
        assert_eq!(back.content_guid(), md.guid);
    }
}
