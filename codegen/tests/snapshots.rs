//! The generated code of every robot file, formatted, for review: one snapshot per generated
//! function (its public function and the body compiled in copies), one for the type with its
//! doc comment and constants, one for the trait impl, so that a diff shows which function
//! changed. The facade's private path (`::dh_dynamics::__private::`) is left out of the
//! snapshots' text for reading; the generated code itself keeps it. `cargo insta review` after
//! a change; CI never writes snapshots, so the committed `.snap` files are the expectation.

use dh_codegen::{parse_robot, pretty};
use quote::ToTokens;

const PRIVATE: &str = "::dh_dynamics::__private::";

/// Formatted items, without the private path.
fn render(items: Vec<syn::Item>) -> String {
    let mut file: syn::File = syn::parse_quote! {};
    file.items = items;
    prettyplease::unparse(&file).replace(PRIVATE, "")
}

/// The name of the type an item implements or declares.
fn declared_type(item: &syn::Item) -> Option<String> {
    match item {
        syn::Item::Struct(s) => Some(s.ident.to_string()),
        syn::Item::Impl(i) => match &*i.self_ty {
            syn::Type::Path(p) => p.path.segments.last().map(|s| s.ident.to_string()),
            _ => None,
        },
        _ => None,
    }
}

/// The sections of one robot's expansion, each with its snapshot name.
fn sections(code: &str) -> Vec<(String, String)> {
    let file: syn::File = syn::parse_str(code).expect("the expansion parses");
    let mut header = Vec::new();
    let mut inherent = None;
    let mut trait_impl = None;
    let mut bodies = Vec::new();
    for item in file.items {
        match &item {
            syn::Item::Impl(i)
                if i.trait_.is_some()
                    && declared_type(&item).is_some_and(|t| !t.starts_with("__")) =>
            {
                trait_impl = Some(item)
            }
            syn::Item::Impl(i) if i.trait_.is_none() => inherent = Some(i.clone()),
            _ if declared_type(&item).is_some_and(|t| t.starts_with("__")) => bodies.push(item),
            _ => header.push(item),
        }
    }
    let inherent = inherent.expect("the robot's impl");
    let (functions, constants): (Vec<_>, Vec<_>) = (inherent.items.iter().cloned())
        .partition(|item| matches!(item, syn::ImplItem::Fn(f) if f.sig.constness.is_none()));
    header.push(syn::Item::Impl(syn::ItemImpl {
        items: constants,
        ..inherent.clone()
    }));
    let mut out = vec![("type".to_owned(), render(header))];
    for function in functions {
        let syn::ImplItem::Fn(f) = &function else {
            unreachable!()
        };
        let text = f.block.to_token_stream().to_string();
        // The body it dispatches to, by its type's name.
        let body: Vec<syn::Item> = (bodies.iter())
            .filter(|b| {
                let ty = declared_type(b).expect("a body's type");
                text.split(|c: char| !(c.is_alphanumeric() || c == '_'))
                    .any(|word| word == ty)
            })
            .cloned()
            .collect();
        let mut items = vec![syn::Item::Impl(syn::ItemImpl {
            items: vec![function.clone()],
            ..inherent.clone()
        })];
        items.extend(body);
        out.push((f.sig.ident.to_string(), render(items)));
    }
    out.push((
        "trait_impl".to_owned(),
        render(trait_impl.into_iter().collect()),
    ));
    out
}

#[test]
fn generated_code_of_every_robot_file() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    files.sort();
    assert!(files.len() >= 3);
    for path in files {
        let display = format!("robots/{}", path.file_name().unwrap().to_string_lossy());
        let robot = parse_robot(&display, &std::fs::read_to_string(&path).unwrap()).unwrap();
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        let sections = sections(&pretty(&robot, &display));
        // Every function of the table has its section.
        for function in dh_codegen::Function::all() {
            assert!(
                sections.iter().any(|(name, _)| name == function.name()),
                "{stem}: no section for {}",
                function.name()
            );
        }
        insta::with_settings!({
            snapshot_path => format!("snapshots/{stem}"),
            prepend_module_to_snapshot => false,
            omit_expression => true,
        }, {
            for (name, text) in sections {
                insta::assert_snapshot!(name, text);
            }
        });
    }
}
